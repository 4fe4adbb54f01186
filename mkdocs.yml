site_name: pancat
site_description: Pantograph–catenary dynamic interaction under turbulent cross-wind
repo_name: pancat
docs_dir: docs
site_dir: site
strict: true
theme:
  name: material
  font: false            # no web fonts: the site works offline
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight
markdown_extensions:
  - admonition
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.snippets:
      base_path: [.]
      check_paths: true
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
              warn_missing_types: false
              warn_unknown_params: false
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            heading_level: 2
            members_order: source
            show_signature_annotations: true
            separate_signature: true
            filters: ["!^_"]
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Design and conventions: design.md
  - User guide:
      - Install and first run: guide/install.md
      - Running a scenario: guide/run.md
      - Scenario files: guide/scenario-files.md
      - Catenary files and API: guide/catenary.md
      - Pantograph models and API: guide/pantograph.md
      - Wind: guide/wind.md
      - The Pombo 2009 study: guide/study.md
      - Validating: guide/validate.md
      - Service limits (sweeps): guide/service-limits.md
      - Sweeps at scale: guide/sweeps.md
      - Outputs and statistics: guide/outputs.md
      - Provenance, reruns, logging: guide/provenance.md
      - Recordings: guide/recordings.md
      - Notebooks: guide/notebooks.md
      - Ensembles: guide/ensembles.md
      - Performance: guide/performance.md
      - Reliability: guide/reliability.md
      - Imperfect lines: guide/imperfect-lines.md
      - Real lines (curved track): guide/real-lines.md
      - Real lines (tension lengths and overlaps): guide/overlaps.md
      - Editor support (JSON Schemas): guide/schemas.md
  - Physics and modelling:
      - Catenary: physics/catenary.md
      - Pantograph: physics/pantograph.md
      - Contact: physics/contact.md
      - Coupled loop: physics/coupling.md
      - Wind and aerodynamics: physics/wind.md
      - Documented choices: physics/choices.md
  - Reference data:
      - EN 50318 reference set: sources/en50318.md
      - CX pantograph tables: sources/cx_tables.md
      - CX reconstruction: sources/cx_reconstruction.md
      - LN5 catenary: sources/ln5.md
      - Service criteria: sources/service_criteria.md
      - Wind parameters: sources/wind.md
  - Results:
      - EN 50318 validation: validation/en50318.md
      - Pombo 2009 study: validation/pombo2009.md
      - Measured benchmarks: validation/benchmarks.md
  - API reference:
      - Overview: api/index.md
      - pancat: api/pancat.md
      - pancat.catenary: api/catenary.md
      - pancat.pantograph: api/pantograph.md
      - pancat.coupling: api/coupling.md
      - pancat.kernels: api/kernels.md
      - pancat.montecarlo: api/montecarlo.md
      - pancat.results: api/results.md
      - pancat.recorders: api/recorders.md
      - pancat.schemas: api/schemas.md
      - pancat.sweep: api/sweep.md
      - pancat.studies: api/studies.md
      - pancat.validation: api/validation.md
      - wind: api/wind.md
