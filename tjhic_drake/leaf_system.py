"""The base of every LeafSystem this project writes in Python: pydrake's LeafSystem,
without a per-step cost that a Python subclass pays for nothing.

**The pydrake quirk.** After each unrestricted update, Drake's Simulator asks every
system for its witness functions (System::GetWitnessFunctions, which calls the virtual
DoGetWitnessFunctions). For a Python subclass, pydrake's trampoline asks pybind11 whether
Python overrides that method, by looking ``DoGetWitnessFunctions`` up on the instance.
pybind11 caches the answer "not overridden" only when the lookup finds a C++ function;
pydrake binds no ``DoGetWitnessFunctions``, so the lookup fails, nothing is cached, and
every step pays for the failed attribute lookup again: about 4 µs per Python system per
step (docs/performance.md). A class attribute that is a C++ function
(``LeafSystem.get_name``, any would do) makes the lookup succeed on a C++ function, so
pybind11 caches "not overridden" once and calls LeafSystem's own DoGetWitnessFunctions,
which declares none, as before (tests/test_leaf_system.py checks that every system of
the main diagram still has none). A subclass that wants witness functions would define
the method in Python, which replaces this attribute.
"""

from pydrake.systems.framework import LeafSystem


class PythonLeafSystem(LeafSystem):
    """pydrake's LeafSystem, with the witness-function lookup cached (module
    docstring)."""

    DoGetWitnessFunctions = LeafSystem.get_name
