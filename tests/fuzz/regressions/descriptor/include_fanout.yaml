crease: 1
name: t
source: {plugin: probe_source}
stages:
  - include: part.yaml
---8<---
stages:
  - include: sub/../part.yaml
  - include: sub/../part.yaml
  - include: sub/../part.yaml
  - include: sub/../part.yaml
  - include: sub/../part.yaml
  - include: sub/../part.yaml
