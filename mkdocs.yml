# The documentation site: MkDocs with the Material theme, the API reference from
# the docstrings by mkdocstrings. Build it with
#   python3 -m pip install -e ".[docs]" && python3 -m mkdocs build --strict -d /tmp/site
# (or `python3 -m mkdocs serve` to read it at http://127.0.0.1:8000). The scenario,
# sweep and API reference pages are generated at build time by docs/gen_reference.py.
site_name: drake-redundancy
site_description: Redundancy resolution and adaptive control of redundant robots as Drake diagrams
strict: true
# Every link, anchor and page checked: a broken one is a warning, so an error.
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
docs_dir: docs
exclude_docs: |
  *.py
hooks:
  - docs/gen_reference.py
theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
markdown_extensions:
  - attr_list
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            docstring_options:
              # The docstrings name their arguments without repeating the types,
              # sometimes two at a time ("a, b: ..."): no warnings for either.
              warn_missing_types: false
              warn_unknown_params: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            filters: ["!^_"]
            show_signature_annotations: false
            separate_signature: true
nav:
  - Home: index.md
  - Getting started: getting_started.md
  - Design: design.md
  - Methods:
      - methods/index.md
      - Multi-priority control (Theorems 1 and 2): methods/multipriority.md
      - The mobile manipulator plant: methods/mobile_manipulator.md
      - EGPM and the fuzzy self-motion planner: methods/egpm_fuzzy.md
      - RANNC: methods/rannc.md
      - DLS-GPM: methods/dls_gpm.md
      - Hierarchical QP: methods/hierarchical_qp.md
      - Every method on every robot: methods/comparison.md
  - Scenarios:
      - scenarios.md
      - Scenario reference: reference/scenario_fields.md
  - Sweeps:
      - sweeps.md
      - Sweep reference: reference/sweep_fields.md
  - Results file: results.md
  - Bad input and exit codes: bad_input.md
  - Performance: performance.md
  - RANNC learning, measured: seed000_learning.md
  - Custom objectives: custom_objectives.md
  - Bring your own robot: own_robot.md
  - Moved modules: moved.md
  - API reference:
      - api/index.md
