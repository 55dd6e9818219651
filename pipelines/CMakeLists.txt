# Pipelines are data; nothing to build.
