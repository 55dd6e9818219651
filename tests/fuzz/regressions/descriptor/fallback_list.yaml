crease: 1
name: t
source: {plugin: probe_source}
stages:
  - {id: a, plugin: probe, params: {label: x}}
  - {id: b, plugin: probe, params: {label: x}, fallback_for: [a]}
