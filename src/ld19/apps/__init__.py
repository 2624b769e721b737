"""The applications, the top layer: everything that prints, renders, returns exit codes or runs a process.

- :mod:`ld19.apps.cli`: the ``ld19`` command (entry point ``ld19.apps.cli:main``; also ``python -m ld19``).
- :mod:`ld19.apps.demo`: ``run_demo``, one closed-loop run with a summary, a PNG and a JSON (``ld19 demo``).
- :mod:`ld19.apps.evaluate` / :mod:`ld19.apps.report`: the behaviour families over many rooms and scenarios, and
  the markdown tables of the results (``ld19 evaluate``).
- :mod:`ld19.apps.plot`: PNG pictures of scans (robot frame) and of simulated runs (world frame), with matplotlib.
- :mod:`ld19.apps.convert`: ``run_convert``, logs to Parquet here or on Dask, with a printed summary
  (``ld19 convert``).
- :mod:`ld19.apps.virtual`: the virtual LD19 as a live source of scans for ``ld19 serve`` and ``ld19 view``.
- :mod:`ld19.apps.soak`: ``python -m ld19.apps.soak``, an hour of the virtual sensor through a pty with faults.

Every import here runs downward, to the adapters (``ld19.io``, ``ld19.fleet``), the simulator (``ld19.sim``),
the pipeline and the protocol; nothing below imports this package. ``import ld19`` does not import it.
"""
