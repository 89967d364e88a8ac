"""The C runtime API version the generated code is written for.

Every generated C file checks it against ``SMFC_RUNTIME_VERSION`` of ``c_runtime/smfc_runtime.h``
with ``#error``; bump both together whenever a runtime name, signature or table layout changes
(tests/test_runtime_api.py keeps them equal).
"""

from __future__ import annotations

#: ``SMFC_RUNTIME_VERSION`` of c_runtime/smfc_runtime.h
RUNTIME_VERSION = 2
