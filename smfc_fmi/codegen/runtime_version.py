"""The version of the C runtime API the generated code is written for (c_runtime/smfc_runtime.h
SMFC_RUNTIME_VERSION; every generated .c file checks it with #error)."""

RUNTIME_VERSION = 1
