crease: 1
name: t
source: {plugin: probe_source}
stages:
  - {id: a, plugin: probe, params: {label: x, gain: .nan}}
