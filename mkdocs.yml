# The documentation site: `mkdocs serve` to read it locally, `mkdocs build --strict` checks it
# (a broken link or a missing reference fails; tests/test_docs.py runs it). Needs the [docs] extra.
site_name: nico-life
site_description: A lifelong-learning NICO humanoid; GWR maps, Hebbian links, a SQLite memory.
repo_name: nico-life
docs_dir: docs
site_dir: site
strict: true
hooks: [tools/mkdocs_hooks.py]
theme:
  name: material
  features: [navigation.sections, navigation.top, content.code.copy, search.highlight]
  palette:
    - scheme: default
      primary: red
      accent: red
plugins:
  - search
  - mkdocstrings:
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: google
            show_source: false
            show_root_heading: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            merge_init_into_class: true
            show_if_no_docstring: false
            # the code's types live in its signatures (some, e.g. paths, are left open there)
            docstring_options: {warn_missing_types: false}
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc: {permalink: true}
  - pymdownx.superfences
  - pymdownx.highlight
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  links:
    not_found: warn
    anchors: warn
not_in_nav: |
  /results.md
nav:
  - Getting started: index.md
  - What you get: what-you-get.md
  - Tutorials:
      - A scenario with a change, and its adaptation: tutorials/scenario-change.md
      - Add an event kind: tutorials/event-kind.md
      - Add a skill: tutorials/skill.md
      - Memories and sweeps in pandas: tutorials/pandas.md
      - Snapshots and forks, for what-if runs: tutorials/snapshots-forks.md
      - Gymnasium, and reinforcement learning: tutorials/gymnasium.md
      - Reproduce the paper: paper.md
  - Guides:
      - Using nico-life: guides/using.md
      - Sweeps: guides/sweeps.md
      - A long life, disks, snapshots: guides/long-life.md
      - Rerun recordings: guides/rerun.md
      - The physical NICO: guides/physical.md
  - Concepts:
      - One step of the agent: concepts/one-step.md
      - Skills and the library: concepts/library.md
      - Two worlds: concepts/worlds.md
      - A NICO as imperfect as the real one: concepts/reality.md
      - Readouts: concepts/readouts.md
      - What the learner senses: concepts/senses.md
      - A start from nothing: concepts/from-nothing.md
      - The memory store: concepts/memory.md
      - The memory's schema: schema.md
      - Experience rows: concepts/experience-rows.md
      - The benchmark of changes: concepts/changes.md
      - The lifelong metrics: concepts/metrics.md
  - Reference:
      - The command line: reference/cli.md
      - Scenario files: reference/scenarios.md
      - Scenario fields: reference/scenario-fields.md
      - Event kinds: reference/event-kinds.md
      - The Python API: reference/api.md
      - The library's modules: reference/library.md
  - Benchmarks: benchmarks.md
