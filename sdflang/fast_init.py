"""A faster ``__init__`` for the frozen dataclasses the compiler makes by the ten thousand.

A frozen dataclass's generated ``__init__`` sets each field through ``object.__setattr__``
(its own ``__setattr__`` refuses): about twice the time of a plain class's. The parser makes a
:class:`~sdflang.source.Span` per token and node, the checker a value per node, the analysis
intervals and boxes per node; in a 10,000-node scene those constructors were a tenth of the
compile. :func:`fast_frozen_init` gives such a class an ``__init__`` with the same signature
(fields in order, their defaults) that writes the fields into the new instance's ``__dict__``
directly. Everything else stays the dataclass's own: equality, hashing, ``repr``, the refusal
of assignment, :func:`dataclasses.replace` (which calls this ``__init__``).
"""

from __future__ import annotations

import dataclasses


def fast_frozen_init(cls: type) -> type:
    """Replace the ``__init__`` of a frozen dataclass (without ``__slots__``, ``__post_init__``,
    ``InitVar`` or default factories) by one that fills ``__dict__`` directly."""
    parameters = getattr(cls, "__dataclass_params__", None)
    if parameters is None or not parameters.frozen:
        raise TypeError(f"{cls.__name__} is not a frozen dataclass")
    if "__slots__" in cls.__dict__ or hasattr(cls, "__post_init__"):
        raise TypeError(f"{cls.__name__}: fast_frozen_init needs a class with __dict__ and no __post_init__")
    fields = [f for f in dataclasses.fields(cls) if f.init]
    if len(fields) != len(dataclasses.fields(cls)) or any(
            f.default_factory is not dataclasses.MISSING or f.kw_only for f in fields):
        raise TypeError(f"{cls.__name__}: fast_frozen_init takes fields with plain defaults only")
    defaults = {f"_default_{f.name}": f.default for f in fields if f.default is not dataclasses.MISSING}
    signature = ", ".join(f.name if f.default is dataclasses.MISSING else f"{f.name}=_default_{f.name}"
                          for f in fields)
    body = "".join(f"\n    fields[{f.name!r}] = {f.name}" for f in fields) or "\n    pass"
    source = f"def __init__(self, {signature}):\n    fields = self.__dict__{body}\n"
    namespace: dict = {}
    exec(source, dict(defaults), namespace)  # noqa: S102 - generated from the field names, as dataclasses does
    init = namespace["__init__"]
    init.__qualname__ = f"{cls.__qualname__}.__init__"
    init.__doc__ = cls.__init__.__doc__
    cls.__init__ = init
    return cls
