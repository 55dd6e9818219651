crease: 1
name: t
source: {plugin: probe_source}
stages:
  - {id: a, plugin: probe, params: {label: x}}
outputs: {grasp: a.nothing, candidates: [1]}
