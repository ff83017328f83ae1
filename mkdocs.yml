# The documentation site: `mkdocs serve` to browse it while editing, `mkdocs build --strict`
# to write it into build/site (run.sh test builds it). Needs the `docs` extra of pyproject.toml.
site_name: liftoff
site_description: Fast, exact hybrid dynamics of a simple jumping robot (Aguilar et al., PRL 2012)
docs_dir: docs
site_dir: build/site
exclude_docs: |
  hooks/
watch:
  - python/liftoff
# Every kind of broken link is a warning, so that --strict fails on it.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy

nav:
  - Overview: index.md
  - The model: model.md
  - The CVODE path: cvode.md
  - The exact method: exact.md
  - Waveforms: waveforms.md
  - The motor and its limits: motor.md
  - Substrates: substrates.md
  - Optimal actuation: optimize.md
  - Substrates on the numerical path: substrates-solver.md
  - Sweeps and the store: sweeps.md
  - Sweeps on a Dask cluster: dask.md
  - Hardening: hardening.md
  - Performance: performance.md
  - ARKODE against CVODE: arkode.md
  - heyoka.py against CVODE: heyoka.md
  - The paper's claims: claims.md
  - Layout: layout.md
  - Python API: api.md

markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [python]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            members_order: source
            heading_level: 3
            filters: public
            show_symbol_type_heading: true
            show_symbol_type_toc: true

hooks:
  - docs/hooks/docstrings.py
