site_name: ld19
site_description: A sans-I/O Python library for the LDROBOT LD19 2-D lidar family, with pure robot behaviours
docs_dir: docs
exclude_docs: |
  *.py
strict: true
theme:
  name: material
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences
  - pymdownx.snippets:
      base_path: ["."]
      check_paths: true
# docs/reference_pages.py: a reference page per public module, made at build time, and their place under Reference.
hooks:
  - docs/reference_pages.py
plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [src]
          options:
            extensions:
              - docs/griffe_ext.py:ProjectDocstrings
            docstring_style: numpy
            show_root_heading: true
            show_source: false
            members_order: source
            filters: public
            show_if_no_docstring: true
            show_signature_annotations: true
            separate_signature: true
validation:
  omitted_files: warn
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn
nav:
  - Home: index.md
  - Start here:
      - Install: start/install.md
      - Your first robot: start/first-robot.md
      - On the hardware: start/hardware.md
      - Troubleshooting: start/troubleshooting.md
  - Guides:
      - Streaming and configuration: guides/streaming.md
      - Models and commands: guides/models.md
      - Behaviours: guides/behaviours.md
      - A behaviour of your own: guides/own-behaviour.md
      - The demo and the evaluation: guides/evaluation.md
      - Recording and logs: guides/recording.md
      - ROS 2 bags, MCAP and Foxglove: guides/ros.md
      - The browser view: guides/view.md
      - Fleet conversion on Dask: guides/fleet.md
      - Testing your robot code: testing.md
      - Scaling to a fleet: scaling.md
  - Reference:
      - reference/index.md
      # then a page per public module, grouped by package: docs/reference_pages.py adds them
  - Design:
      - Architecture: architecture.md
      - The wire protocol: design/protocol.md
      - Reliability: reliability.md
      - Benchmarks: design/benchmarks.md
