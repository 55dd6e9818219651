crease: 1
name: t
source: {plugin: probe_source}
stages:
  - {id: a, plugin: probe, params: {{x: 1}: 2, label: x}}
