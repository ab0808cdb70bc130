"""Stable content fingerprints of what produced a result, for the keys of stored results.

:func:`fingerprint` hashes (SHA-256) a canonical JSON form of a value that is the same in
every process: no ``id``, no memory address, no dict or set order, no ``repr`` of an object.

=====================  ====================================================================
value                  canonical form
=====================  ====================================================================
None, bool, int,       themselves (a float by its shortest round-trip form); a string that
float, str             names a registered plugin (groups atmospheres, aerodynamics, heating,
                       constraints, objectives) also brings in that plugin's class identity:
                       ``HeatRateLimit(model="chapman")`` depends on Chapman's code
tuple, list, set,      their items (a set's and a mapping's sorted)
mapping
NumPy array, scalar    dtype, shape and a hash of the data; a scalar as a number
enum member            its class and value
dataclass instance     its class identity and its fields
other object           its class identity and its state: ``__getstate__`` if its class
                       defines one, else ``__dict__`` and ``__slots__``, else what pickling
                       would store (``__reduce_ex__``)
class                  its identity
function               its identity: module, name, code, defaults and closure values
=====================  ====================================================================

A class's *identity* is ``module:qualname`` and, for a class outside the hgvmodel core
package (built-in plugins in ``hgvmodel_plugins``, studies, a researcher's package, a script)
its distribution's name and version and a hash of its module's source (of the class's source
when the module has no file, of its methods' code when neither is available), and the same
for its bases outside the core. A plugin class of the core (a subclass of a plugin group's
base class, e.g. :class:`~hgvmodel.constraints.HeatRateLimit`) has its class source hashed;
the rest of the core is covered by the hgvmodel version that every key holds.

A value that has none of these forms -- a lock, an open file, a generator, a C object that
cannot be pickled -- raises :class:`~hgvmodel.errors.FingerprintError` naming its type and
where it sits; a caller then treats the result as not resumable.

Module sources are read once per process (per module object), so the hash is of the file as
it was when first fingerprinted; edit a plugin, then rerun.
"""

from __future__ import annotations

import dataclasses
import enum
import functools
import hashlib
import inspect
import json
import sys
import types
from collections.abc import Mapping
from importlib import metadata
from pathlib import PurePath

import numpy as np

from hgvmodel import registry
from hgvmodel.errors import FingerprintError

#: Plugin groups whose names, found in a value, bring in the plugin's identity.
REFERENCE_GROUPS = ("atmospheres", "aerodynamics", "heating", "constraints", "objectives")
#: Largest number of values one fingerprint walks (a guard against runaway object graphs).
MAX_NODES = 2_000_000

_CLASS_IDENTITIES: dict[type, dict] = {}
_MODULE_DIGESTS: dict[str, tuple[object, str | None]] = {}


def fingerprint(value: object) -> str:
    """The hex SHA-256 of ``value``'s canonical form (see the module docstring)."""
    return hashlib.sha256(canonical_text(value).encode()).hexdigest()


def canonical_text(value: object) -> str:
    """``value``'s canonical form as JSON text (what :func:`fingerprint` hashes)."""
    walker = _Canonical()
    tree = walker.value(value, "value")
    document = {"value": tree, "classes": walker.classes, "plugins": walker.plugins}
    return json.dumps(document, sort_keys=True, separators=(",", ":"))


def registered_plugins() -> dict[str, dict[str, object]]:
    """Every loadable plugin of :data:`REFERENCE_GROUPS`, ``{group: {name: plugin}}`` (a
    value to fingerprint for results that may depend on any of them)."""
    found: dict[str, dict[str, object]] = {}
    for attribute in REFERENCE_GROUPS:
        group = getattr(registry, attribute)
        found[group.group] = {name: group.get(name) for name in group.names()}
    return found


def clear_caches() -> None:
    """Forget class identities, module hashes and distribution versions (after a plugin
    package is reinstalled in this process)."""
    _CLASS_IDENTITIES.clear()
    _MODULE_DIGESTS.clear()
    _distribution_of.cache_clear()


def _is_core(module: str) -> bool:
    return module == "hgvmodel" or module.startswith("hgvmodel.")


def _is_standard_library(module: str) -> bool:
    return module.split(".")[0] in sys.stdlib_module_names or module == "builtins"


def _traced_bases(cls: type) -> list[type]:
    """The bases of ``cls`` whose code a fingerprint traces (not the core's, not Python's)."""
    return [
        base
        for base in cls.__mro__[1:]
        if not _is_core(base.__module__) and not _is_standard_library(base.__module__)
    ]


def _plugin_names() -> dict[str, list[tuple[str, type]]]:
    """Every loadable plugin name of :data:`REFERENCE_GROUPS` -> ``[(group, class)]``."""
    names: dict[str, list[tuple[str, type]]] = {}
    for attribute in REFERENCE_GROUPS:
        group = getattr(registry, attribute)
        for name in group.names():
            names.setdefault(name, []).append((group.group, group.get(name)))
    return names


def _plugin_bases() -> tuple[type, ...]:
    bases = (getattr(registry, attribute).base for attribute in REFERENCE_GROUPS)
    return tuple(base for base in bases if base is not None)


class _Canonical:
    """One walk over a value: its tree, and the class identities and plugins it refers to."""

    def __init__(self) -> None:
        self.classes: dict[str, dict] = {}
        self.plugins: dict[str, str] = {}
        self.path: set[int] = set()  # ids of the containers being walked (cycles only)
        self.nodes = 0
        self.names: dict[str, list[tuple[str, type]]] | None = None  # plugin names, when needed

    def value(self, value: object, where: str):  # noqa: PLR0911 -- one branch per form
        self.nodes += 1
        if self.nodes > MAX_NODES:
            raise FingerprintError(type(value), where, f"more than {MAX_NODES} values")
        if value is None or (
            isinstance(value, bool | int | float) and not isinstance(value, enum.Enum)
        ):
            return value
        if isinstance(value, str) and not isinstance(value, enum.Enum):
            self._plugin_reference(value)
            return value
        if isinstance(value, enum.Enum):
            return {"enum": self.class_key(type(value)), "value": self.value(value.value, where)}
        if isinstance(value, np.ndarray):
            return self._array(value, where)
        if isinstance(value, np.generic):
            return self.value(value.item(), where)
        if isinstance(value, bytes | bytearray):
            return {"bytes": hashlib.sha256(bytes(value)).hexdigest()}
        if isinstance(value, PurePath):
            return {"path": str(value)}
        if isinstance(value, type):
            return {"type": self.class_key(value)}
        return self._nested(value, where)

    def _nested(self, value: object, where: str):
        marker = id(value)
        if marker in self.path:
            return {"cycle": where}
        self.path.add(marker)
        try:
            return self._container(value, where)
        finally:
            self.path.discard(marker)

    def _container(self, value: object, where: str):
        if isinstance(value, tuple | list):
            return [self.value(item, f"{where}[{i}]") for i, item in enumerate(value)]
        if isinstance(value, set | frozenset):
            items = [self.value(item, f"{where}{{}}") for item in value]
            return {"set": sorted(items, key=_sort_key)}
        if isinstance(value, Mapping):
            items = [
                [self.value(key, f"{where} key"), self.value(item, f"{where}[{key!r}]")]
                for key, item in value.items()
            ]
            return {"mapping": sorted(items, key=lambda pair: _sort_key(pair[0]))}
        if callable(value) and _is_function_like(value):
            return self.function(value, where)
        return self._object(value, where)

    def _array(self, array: np.ndarray, where: str):
        if array.dtype.hasobject:
            return {"object_array": self.value(array.tolist(), where), "shape": array.shape}
        data = np.ascontiguousarray(array).tobytes()
        return {
            "array": array.dtype.str,
            "shape": list(array.shape),
            "sha256": hashlib.sha256(data).hexdigest(),
        }

    def _object(self, value: object, where: str):
        cls = type(value)
        if dataclasses.is_dataclass(value):
            state = {item.name: getattr(value, item.name) for item in dataclasses.fields(value)}
        elif _defines_getstate(cls):
            state = value.__getstate__()
        elif hasattr(value, "__dict__") or _slot_names(cls):
            state = dict(getattr(value, "__dict__", {}))
            state.update(
                {name: getattr(value, name) for name in _slot_names(cls) if hasattr(value, name)}
            )
        else:
            state = self._reduced(value, where)
        if isinstance(state, dict) and all(isinstance(name, str) for name in state):
            attributes = [
                [name, self.value(item, f"{where}.{name}")] for name, item in state.items()
            ]
            return {"object": self.class_key(cls), "attributes": sorted(attributes)}
        return {"object": self.class_key(cls), "state": self.value(state, where)}

    def _reduced(self, value: object, where: str):
        try:
            reduced = value.__reduce_ex__(4)
        except Exception as error:  # noqa: BLE001 -- whatever it raises, it has no state to hash
            raise FingerprintError(type(value), where, f"{type(error).__name__}: {error}") from None
        if isinstance(reduced, str) or not isinstance(reduced, tuple):
            raise FingerprintError(type(value), where, "it has no state that can be read")
        return list(reduced[1:])  # the constructor is the class, whose identity is taken

    def function(self, function, where: str):
        """A function's (or method's, or partial's) identity and what it closes over."""
        if isinstance(function, functools.partial):
            return {
                "partial": self.value(function.func, where),
                "args": self.value(function.args, where),
                "keywords": self.value(function.keywords, where),
            }
        if isinstance(function, types.MethodType):
            return {
                "method": self.value(function.__func__, where),
                "self": self.value(function.__self__, f"{where}.__self__"),
            }
        module = getattr(function, "__module__", None) or "builtins"  # a ufunc's is numpy
        name = f"{module}:{getattr(function, '__qualname__', getattr(function, '__name__', '?'))}"
        code = getattr(function, "__code__", None)
        if code is None or _is_core(module):  # builtins and the core: by name
            return {"function": name}
        closure = [cell.cell_contents for cell in function.__closure__ or ()]
        source = _module_digest(module)
        return {
            "function": name,
            "module_source": source,
            "code": self.code(code, function.__globals__, where) if source is None else None,
            "defaults": self.value(function.__defaults__, f"{where} defaults"),
            "keyword_defaults": self.value(function.__kwdefaults__, f"{where} defaults"),
            "closure": self.value(closure, f"{where} closure"),
        }

    def code(self, code: types.CodeType, namespace: dict, where: str):
        """A code object's instructions and constants, and the plain values of the globals it
        reads (for code whose module source cannot be read)."""
        constants = [
            self.code(c, namespace, where)
            if isinstance(c, types.CodeType)
            else self.value(c, where)
            for c in code.co_consts
        ]
        plain = {
            name: namespace[name]
            for name in code.co_names
            if name in namespace and _is_plain(namespace[name])
        }
        return {
            "bytecode": code.co_code.hex(),
            "constants": constants,
            "names": list(code.co_names),
            "arguments": [code.co_argcount, code.co_kwonlyargcount, list(code.co_varnames)],
            "globals": self.value(plain, f"{where} globals"),
        }

    def class_key(self, cls: type) -> str:
        """``module:qualname`` of ``cls``, its identity (and its bases') in the table."""
        key = f"{cls.__module__}:{cls.__qualname__}"
        if key not in self.classes:
            self.classes[key] = class_identity(cls)
            for base in _traced_bases(cls):
                self.class_key(base)
        return key

    def _plugin_reference(self, text: str) -> None:
        if self.names is None:
            self.names = _plugin_names()
        for group, plugin in self.names.get(text, ()):
            if isinstance(plugin, type):
                self.plugins[f"{group}:{text}"] = self.class_key(plugin)


def class_identity(cls: type) -> dict:
    """What identifies the code of class ``cls`` (see the module docstring); cached."""
    cached = _CLASS_IDENTITIES.get(cls)
    if cached is not None:
        return cached
    key = f"{cls.__module__}:{cls.__qualname__}"
    identity: dict = {"class": key}
    if _is_core(cls.__module__):
        plugin_bases = _plugin_bases()
        if issubclass(cls, plugin_bases) and cls not in plugin_bases:
            identity["class_source"] = _class_source_digest(cls)
    elif _is_standard_library(cls.__module__):  # Python's version covers it
        identity["distribution"] = ["python", sys.version.split()[0]]
    else:
        identity["distribution"] = _distribution_of(cls.__module__.split(".")[0])
        identity["module_source"] = _module_digest(cls.__module__)
        identity["bases"] = [f"{b.__module__}:{b.__qualname__}" for b in _traced_bases(cls)]
        if identity["module_source"] is None:
            identity["class_source"] = _class_source_digest(cls)
            if identity["class_source"] is None:
                identity["body"] = _class_body(cls)
    _CLASS_IDENTITIES[cls] = identity
    return identity


def _class_body(cls: type) -> dict:
    """The code of a class's methods and its other attributes (no source available)."""
    walker, body = _Canonical(), {}
    for name, attribute in sorted(vars(cls).items()):
        if name in ("__dict__", "__weakref__", "__module__", "__qualname__"):
            continue
        if isinstance(attribute, staticmethod | classmethod):
            attribute = attribute.__func__
        if isinstance(attribute, property):
            attribute = (attribute.fget, attribute.fset, attribute.fdel)
        where = f"class {cls.__qualname__}.{name}"
        if isinstance(attribute, types.FunctionType):
            body[name] = walker.code(attribute.__code__, attribute.__globals__, where)
        elif not isinstance(attribute, types.MemberDescriptorType | types.GetSetDescriptorType):
            body[name] = walker.value(attribute, where)
    return {"attributes": body, "classes": walker.classes, "plugins": walker.plugins}


def _module_digest(module_name: str) -> str | None:
    """SHA-256 of the source file of module ``module_name`` (``None`` if it has none)."""
    module = sys.modules.get(module_name)
    cached = _MODULE_DIGESTS.get(module_name)
    if cached is not None and cached[0] is module:
        return cached[1]
    digest = None
    try:
        path = inspect.getsourcefile(module) if module is not None else None
        if path is not None:
            with open(path, "rb") as handle:
                digest = hashlib.sha256(handle.read()).hexdigest()
    except (OSError, TypeError):
        digest = None
    _MODULE_DIGESTS[module_name] = (module, digest)
    return digest


def _class_source_digest(cls: type) -> str | None:
    try:
        return hashlib.sha256(inspect.getsource(cls).encode()).hexdigest()
    except (OSError, TypeError):
        return None


@functools.cache
def _distribution_of(top_level: str) -> list[str] | None:
    """``[name, version]`` of the distribution that installs import package ``top_level``:
    found through the plugin entry points, else by the package's own name, else by scanning
    every installed distribution's files (once per process)."""
    if top_level == "__main__":
        return None
    names = registry.entry_point_distributions().get(top_level)
    if not names:
        try:
            metadata.distribution(top_level)
            names = [top_level]
        except metadata.PackageNotFoundError:
            names = sorted(set(metadata.packages_distributions().get(top_level, ())))
    if not names:
        return None
    name = names[0]
    try:
        return [name, metadata.version(name)]
    except metadata.PackageNotFoundError:
        return [name, None]


def _sort_key(item) -> str:
    return json.dumps(item, sort_keys=True)


def _is_function_like(value) -> bool:
    return isinstance(
        value,
        types.FunctionType
        | types.BuiltinFunctionType
        | types.MethodType
        | functools.partial
        | np.ufunc,
    )


def _defines_getstate(cls: type) -> bool:
    getstate = getattr(cls, "__getstate__", None)
    return getstate is not None and getstate is not getattr(object, "__getstate__", None)


def _slot_names(cls: type) -> list[str]:
    names = []
    for klass in cls.__mro__:
        slots = vars(klass).get("__slots__", ())
        names.extend([slots] if isinstance(slots, str) else slots)
    return [name for name in names if name not in ("__dict__", "__weakref__")]


def _is_plain(value) -> bool:
    if value is None or isinstance(value, bool | int | float | str):
        return True
    return isinstance(value, tuple) and all(_is_plain(item) for item in value)
