# The documentation site: `bash scripts/run.sh docs` builds it (strict) into build/site/.
# Why MkDocs Material + mkdocstrings + mkdocs-jupyter: docs/development.md#the-documentation-site.
site_name: robodolphin
site_description: Simulate, optimize and control undulating swimming robots (Shen et al. 2012 reproduced and extended)
docs_dir: docs
site_dir: build/site
strict: true
use_directory_urls: false   # the built site opens from file:// as well as from a web server
exclude_docs: |
  tooling/
hooks:
  - docs/tooling/hooks.py

validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
  not_found: warn

extra_css:
  - stylesheets/extra.css

theme:
  name: material
  font: false               # system fonts: no request to a font host, the site works offline
  features:
    - navigation.sections
    - navigation.indexes
    - navigation.top
    - content.code.copy
    - search.highlight
  palette:
    primary: indigo
    accent: teal

markdown_extensions:
  - admonition
  - attr_list
  - def_list
  - footnotes
  - md_in_html
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight:
      anchor_linenums: false
  - pymdownx.inlinehilite
  - pymdownx.superfences
  - pymdownx.details
  - mdx_truly_sane_lists:
      nested_indent: 2
      truly_sane: true

plugins:
  - search
  - mkdocs-jupyter:
      include: ["*.ipynb"]
      execute: false          # executed by docs/tooling/hooks.py, outside the work tree
      include_source: true
      ignore_h1_titles: true  # the navigation's title, not the notebook's heading
      cache: false
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [bindings]
          options:
            docstring_style: google
            docstring_options:
              # A parameter documented but not in the signature still fails the build (warn_unknown_params);
              # the types come from the annotations, and the duck-typed ones (ax, ds) have none.
              warn_missing_types: false
              returns_multiple_items: false   # a Returns section is one value, over several lines
              returns_named_value: false
            docstring_section_style: table
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            members_order: source
            show_if_no_docstring: false
            filters: ["!^_"]
            heading_level: 2
            show_root_toc_entry: false
            merge_init_into_class: true

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - Your own robot: your-own-robot.md
  - Spatial robots: spatial.md
  - Guide:
      - Command line: command-line.md
      - Python API: python.md
      - Quick-start notebook: quickstart.ipynb
      - Gymnasium environment: envs.md
  - Model:
      - In short: assumptions.md
      - The model: model.md
  - Study:
      - The study report: report.md
      - The study's figures: figures.md
  - Benchmarks:
      - benchmarks/index.md
      - Latest results: benchmarks/latest.md
      - Earlier results: benchmarks/earlier.md
      - Measured figures: measured.md
  - Reference:
      - Command line: reference/cli.md
      - Configuration: reference/config.md
      - Python API:
          - reference/api/index.md
          - robodolphin: reference/api/robodolphin.md
          - config: reference/api/config.md
          - sim: reference/api/sim.md
          - study: reference/api/study.md
          - actuators: reference/api/actuators.md
          - sweeps: reference/api/sweeps.md
          - gait: reference/api/gait.md
          - models and robots: reference/api/models.md
          - figures and animation: reference/api/figures.md
          - studies: reference/api/studies.md
          - files and provenance: reference/api/io.md
  - Development:
      - Architecture: architecture.md
      - The C++ core: design/core.md
      - Development: development.md
