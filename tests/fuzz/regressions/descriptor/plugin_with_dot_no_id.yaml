crease: 1
name: t
source: {plugin: probe_source}
stages:
  - {plugin: probe.x, params: {label: x}}
