crease: 1
name: t
source: {plugin: probe_source}
stages:
  - {id: a/b, plugin: probe, params: {label: x}}
