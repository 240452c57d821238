site_name: hydftc
site_description: Simulation of hydraulic manipulators and fault-tolerant controllers
docs_dir: docs
strict: true
exclude_docs: |
  gen_config_keys.py
validation:
  anchors: warn
  unrecognized_links: warn

theme:
  name: material
  features:
    - navigation.sections
    - navigation.top
    - content.code.copy
    - search.highlight

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.superfences
  - pymdownx.highlight
  - pymdownx.inlinehilite

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            # the numba kernels carry their types in the docstrings, not in annotations
            docstring_options:
              warn_missing_types: false
            show_source: false
            show_root_heading: false
            show_root_toc_entry: false
            show_submodules: false
            members_order: source
            heading_level: 2
            merge_init_into_class: true
            show_signature_annotations: true
            separate_signature: true

nav:
  - Home: index.md
  - User guide:
      - Installation: guide/installation.md
      - First run: guide/first-run.md
      - Configs: guide/configs.md
      - Config keys: guide/config-keys.md
      - References: guide/references.md
      - The URDF annotation: guide/urdf.md
      - Actuator settings: guide/actuator-settings.md
      - Faults: guide/faults.md
      - Controllers: guide/controllers.md
      - Results and records: guide/results.md
      - Command line: guide/cli.md
      - Studies: guide/studies.md
      - Tasks in the workspace: guide/tasks.md
      - Gymnasium environment: guide/gymnasium.md
  - API reference:
      - hydftc: api/hydftc.md
      - hydftc.model: api/model.md
      - hydftc.actuators: api/actuators.md
      - hydftc.scenario: api/scenario.md
      - hydftc.faults: api/faults.md
      - hydftc.plant: api/plant.md
      - hydftc.estimators: api/estimators.md
      - hydftc.controllers: api/controllers.md
      - hydftc.diagnosers: api/diagnosers.md
      - hydftc.simulation: api/simulation.md
      - hydftc.analysis: api/analysis.md
      - hydftc.visualisation: api/visualisation.md
      - hydftc.results: api/results.md
      - hydftc.envs: api/envs.md
      - hydftc.studies: api/studies.md
  - Reproduction: reproduction.md
  - Fault catalogue: fault_catalogue/README.md
  - Reconfiguration: reconfiguration.md
  - Diagnosis: diagnosis.md
  - Isolability tables: isolability.md
  - Convergence: convergence.md
  - Speed: speed.md
  - Assumptions: assumptions.md
  - Developer notes: developer-notes.md
  - "Recipe: a new controller": recipes/controller.md
