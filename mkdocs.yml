# The documentation site: `make docs` builds it into site/ with --strict (a broken link, a missing
# page or a docstring that fails to render fails the build). Tables of backends, presets, CLI
# options and bench.csv columns, the backend pages, the API reference and the results pages are
# generated from the code and results/ at build time (docs/_gen/hooks.py).
site_name: statadj
site_description: QP-based state adjustment of redundant robot manipulators, and a benchmark of QP solvers on it
docs_dir: docs
site_dir: site
use_directory_urls: false  # site/index.html opens from the disk, links and all
exclude_docs: |
  _gen/
hooks:
  - docs/_gen/hooks.py
theme:
  name: material
  font: false  # the system's fonts: the site opens offline, from the disk
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
markdown_extensions:
  - admonition
  - attr_list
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
          paths: [.]
          options:
            docstring_style: numpy
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 3
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            signature_crossrefs: true
            show_if_no_docstring: true
nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - The library: guide/library.md
      - The command line: guide/cli.md
      - The benchmark and its report: guide/benchmark.md
      - Verification: guide/verification.md
      - Sweeps on Dask: guide/sweeps.md
      - The real loop and the baselines: guide/real-loop.md
      - Robots and URDF: guide/robots.md
      - Exporting to qpbenchmark: guide/export.md
      - Your controller: guide/controller.md
  - Solvers:
      - Overview: solvers/index.md
      - e47: solvers/e47.md
      - exact: solvers/exact.md
  - Benchmark method: benchmark-method.md
  - Theory: theory.md
  - Reproducing the paper: paper.md
  - Results:
      - Overview: results.md
  - API reference:
      - Public names: api/index.md
      - Internals the harness uses: api/harness.md
      - Base modules: api/base.md
      - statadj.model: api/model.md
      - statadj.qp: api/qp.md
      - statadj.scheme: api/scheme.md
      - statadj.solvers: api/solvers.md
      - statadj.engine: api/engine.md
      - statadj.runs: api/runs.md
      - statadj.plant: api/plant.md
      - statadj.baselines: api/baselines.md
      - statadj.io: api/io.md
      - statadj.verify: api/verify.md
      - statadj.sweep: api/sweep.md
  - Contributing: contributing.md
