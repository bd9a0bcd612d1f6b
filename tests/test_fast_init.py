"""sdflang.fast_init: the faster constructor of frozen dataclasses behaves as the dataclass's own."""

from __future__ import annotations

import dataclasses
import inspect
import pickle

import pytest

from sdflang.analysis import NodeAnalysis
from sdflang.fast_init import fast_frozen_init
from sdflang.source import Span


@dataclasses.dataclass(frozen=True)
class _Plain:
    name: str
    size: float = 1.0
    tags: tuple = ()


@fast_frozen_init
@dataclasses.dataclass(frozen=True)
class _Fast:
    name: str
    size: float = 1.0
    tags: tuple = ()


def test_same_signature_defaults_and_values_as_the_dataclass():
    def parameters(cls):
        return [(p.name, p.kind, p.default) for p in inspect.signature(cls.__init__).parameters.values()]

    assert parameters(_Fast) == parameters(_Plain)
    for args, kwargs in [(("a",), {}), (("a", 2.0), {}), (("a",), {"tags": (1,)}), ((), {"name": "b", "size": 3.0})]:
        fast, plain = _Fast(*args, **kwargs), _Plain(*args, **kwargs)
        assert dataclasses.astuple(fast) == dataclasses.astuple(plain)
        assert repr(fast).replace("_Fast", "_Plain") == repr(plain)
    with pytest.raises(TypeError):
        _Fast()
    with pytest.raises(TypeError):
        _Fast("a", 1.0, (), 4)


def test_still_frozen_equal_hashable_replaceable_and_picklable():
    span = Span(1, 2, 3, 4)
    with pytest.raises(dataclasses.FrozenInstanceError):
        span.line = 5
    assert span == Span(1, 2, 3, 4) and hash(span) == hash(Span(1, 2, 3, 4)) and span != Span(1, 2, 3, 5)
    assert dataclasses.replace(span, line=9) == Span(9, 2, 3, 4)
    assert pickle.loads(pickle.dumps(span)) == span
    assert "bbox" in inspect.signature(NodeAnalysis.__init__).parameters


def test_refuses_classes_it_cannot_speak_for():
    @dataclasses.dataclass
    class Mutable:
        x: int

    @dataclasses.dataclass(frozen=True)
    class WithFactory:
        x: list = dataclasses.field(default_factory=list)

    @dataclasses.dataclass(frozen=True)
    class WithPostInit:
        x: int

        def __post_init__(self):
            pass

    for cls in (Mutable, WithFactory, WithPostInit):
        with pytest.raises(TypeError):
            fast_frozen_init(cls)
