crease: 1
name: t
source: [probe_source]
stages: []
