"""How the package runs: signals, worker processes, files written whole, progress bars, time limits.

May import: ``core``.
"""
