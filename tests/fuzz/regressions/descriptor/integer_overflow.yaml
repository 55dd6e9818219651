crease: 1
name: t
source: {plugin: probe_source}
stages:
  - {id: a, plugin: probe, params: {label: x, repeat: 99999999999999999999}}
