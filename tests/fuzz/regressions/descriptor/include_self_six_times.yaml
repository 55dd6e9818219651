crease: 1
name: t
source: {plugin: probe_source}
stages:
  - include: part.yaml
---8<---
stages:
  - include: part.yaml
  - include: part.yaml
  - include: part.yaml
  - include: part.yaml
  - include: part.yaml
  - include: part.yaml
