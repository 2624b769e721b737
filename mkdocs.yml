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
      - ld19:
          - ld19: reference/ld19.md
          - ld19.aio: reference/ld19.aio.md
          - ld19.clocks: reference/ld19.clocks.md
          - ld19.commands: reference/ld19.commands.md
          - ld19.crc: reference/ld19.crc.md
          - ld19.decoder: reference/ld19.decoder.md
          - ld19.errors: reference/ld19.errors.md
          - ld19.filters: reference/ld19.filters.md
          - ld19.protocol: reference/ld19.protocol.md
          - ld19.scan: reference/ld19.scan.md
          - ld19.scan_config: reference/ld19.scan_config.md
          - ld19.stamp_clocks: reference/ld19.stamp_clocks.md
          - ld19.stream: reference/ld19.stream.md
          - ld19.validation: reference/ld19.validation.md
      - ld19.io:
          - ld19.io: reference/ld19.io.md
          - ld19.io.foxglove: reference/ld19.io.foxglove.md
          - ld19.io.logs: reference/ld19.io.logs.md
          - ld19.io.port: reference/ld19.io.port.md
          - ld19.io.publish: reference/ld19.io.publish.md
          - ld19.io.pty: reference/ld19.io.pty.md
          - ld19.io.reader: reference/ld19.io.reader.md
          - ld19.io.ros: reference/ld19.io.ros.md
          - ld19.io.salvage: reference/ld19.io.salvage.md
          - ld19.io.serial: reference/ld19.io.serial.md
          - ld19.io.sources: reference/ld19.io.sources.md
          - ld19.io.view: reference/ld19.io.view.md
          - ld19.io.ws_frames: reference/ld19.io.ws_frames.md
          - ld19.io.ws_guard: reference/ld19.io.ws_guard.md
      - ld19.sim:
          - ld19.sim: reference/ld19.sim.md
          - ld19.sim.drive: reference/ld19.sim.drive.md
          - ld19.sim.encode: reference/ld19.sim.encode.md
          - ld19.sim.library: reference/ld19.sim.library.md
          - ld19.sim.loop: reference/ld19.sim.loop.md
          - ld19.sim.metrics: reference/ld19.sim.metrics.md
          - ld19.sim.raycast: reference/ld19.sim.raycast.md
          - ld19.sim.registry: reference/ld19.sim.registry.md
          - ld19.sim.robot: reference/ld19.sim.robot.md
          - ld19.sim.rooms: reference/ld19.sim.rooms.md
          - ld19.sim.scenarios: reference/ld19.sim.scenarios.md
          - ld19.sim.sensor: reference/ld19.sim.sensor.md
          - ld19.sim.sensor_config: reference/ld19.sim.sensor_config.md
          - ld19.sim.tables: reference/ld19.sim.tables.md
          - ld19.sim.truth: reference/ld19.sim.truth.md
          - ld19.sim.world: reference/ld19.sim.world.md
      - ld19.fleet:
          - ld19.fleet: reference/ld19.fleet.md
          - ld19.fleet.log: reference/ld19.fleet.log.md
          - ld19.fleet.run: reference/ld19.fleet.run.md
          - ld19.fleet.schema: reference/ld19.fleet.schema.md
          - ld19.fleet.summary: reference/ld19.fleet.summary.md
      - ld19.testing:
          - ld19.testing: reference/ld19.testing.md
          - ld19.testing.aio: reference/ld19.testing.aio.md
          - ld19.testing.damaged: reference/ld19.testing.damaged.md
          - ld19.testing.fixtures: reference/ld19.testing.fixtures.md
          - ld19.testing.plugin: reference/ld19.testing.plugin.md
          - ld19.testing.profiles: reference/ld19.testing.profiles.md
          - ld19.testing.scan_strategies: reference/ld19.testing.scan_strategies.md
          - ld19.testing.strategies: reference/ld19.testing.strategies.md
      - ld19.apps:
          - ld19.apps: reference/ld19.apps.md
          - ld19.apps.cli: reference/ld19.apps.cli.md
          - ld19.apps.cli.hardware: reference/ld19.apps.cli.hardware.md
          - ld19.apps.cli.live: reference/ld19.apps.cli.live.md
          - ld19.apps.cli.logs: reference/ld19.apps.cli.logs.md
          - ld19.apps.cli.options: reference/ld19.apps.cli.options.md
          - ld19.apps.cli.parser: reference/ld19.apps.cli.parser.md
          - ld19.apps.cli.progress: reference/ld19.apps.cli.progress.md
          - ld19.apps.cli.safety: reference/ld19.apps.cli.safety.md
          - ld19.apps.cli.simulated: reference/ld19.apps.cli.simulated.md
          - ld19.apps.convert: reference/ld19.apps.convert.md
          - ld19.apps.demo: reference/ld19.apps.demo.md
          - ld19.apps.evaluate: reference/ld19.apps.evaluate.md
          - ld19.apps.plot: reference/ld19.apps.plot.md
          - ld19.apps.report: reference/ld19.apps.report.md
          - ld19.apps.soak: reference/ld19.apps.soak.md
          - ld19.apps.virtual: reference/ld19.apps.virtual.md
      - behaviours:
          - behaviours: reference/behaviours.md
          - behaviours.avoid: reference/behaviours.avoid.md
          - behaviours.checks: reference/behaviours.checks.md
          - behaviours.follow: reference/behaviours.follow.md
          - behaviours.guard: reference/behaviours.guard.md
          - behaviours.improved: reference/behaviours.improved.md
          - behaviours.improved.avoid: reference/behaviours.improved.avoid.md
          - behaviours.improved.follow: reference/behaviours.improved.follow.md
          - behaviours.improved.geometry: reference/behaviours.improved.geometry.md
          - behaviours.improved.guard: reference/behaviours.improved.guard.md
          - behaviours.improved.params: reference/behaviours.improved.params.md
          - behaviours.improved.track: reference/behaviours.improved.track.md
          - behaviours.inputs: reference/behaviours.inputs.md
          - behaviours.params: reference/behaviours.params.md
          - behaviours.pid: reference/behaviours.pid.md
          - behaviours.registry: reference/behaviours.registry.md
          - behaviours.twist: reference/behaviours.twist.md
          - behaviours.window: reference/behaviours.window.md
  - Design:
      - Architecture: architecture.md
      - The wire protocol: design/protocol.md
      - Reliability: reliability.md
      - Benchmarks: design/benchmarks.md
