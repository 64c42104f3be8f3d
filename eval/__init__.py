"""The ``ifc-bench`` command: the paper's experiments, those beyond it, and their report.

Layers, each importing only those below it: ``cli``; ``report`` (figures, videos, pages);
``beyond`` (the experiments of the paper's section 5); ``pipeline`` (record, fit, evaluate);
``paper`` (4.1 and 4.2); and the floor: ``config``, ``streams``, ``observation``, ``body``,
``dataset``, ``models``, ``files``, ``stats``, ``primitives``, ``plotting``, ``progress``.
"""
