# The documentation site: ./build.sh docs builds it (mkdocs build --strict: every warning is an
# error) into build/site/. The API reference (docs/api.md) is built from the docstrings by
# mkdocstrings; the pages are the Markdown files of docs/.
site_name: Chaplygin sleigh co-simulation unit
site_description: FMI 2.0/3.0 FMUs of the dissipative Chaplygin sleigh and the harness that reproduces Fedonyuk and Tallapragada (2018)
docs_dir: docs
site_dir: build/site
use_directory_urls: false
theme:
  name: readthedocs
nav:
  - Home: index.md
  - Every sleigh command: commands.md
  - Scenario files: scenarios.md
  - Results beside the paper: results.md
  - Notes on the paper: paper-notes.md
  - API reference: api.md
  - FMU internals: fmu-internals.md
  - Robustness: robustness.md
  - Architecture: architecture.md
  - Tests and benchmarks: benchmarks.md
exclude_docs: |
  *.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            members_order: source
            filters: ["!^_"]
            heading_level: 3
validation:
  omitted_files: info
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
