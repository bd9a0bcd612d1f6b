"""sdflang.gc_pause: the collector is off while compiling, and resuming it walks nothing the compile made."""

from __future__ import annotations

import gc

import sdflang
from sdflang.compile_bench import scene_of_nodes
from sdflang.gc_pause import collector_paused


def test_the_compile_leaves_its_objects_out_of_the_young_generations():
    assert gc.isenabled()
    result = sdflang.compile(scene_of_nodes(200))
    # Resuming plainly would leave the result's thousands of objects in generation 0, its count
    # past the threshold, for the next allocation to walk: they are in the oldest one instead.
    assert gc.get_count()[0] < 50
    young = {id(o) for o in gc.get_objects(generation=0)} | {id(o) for o in gc.get_objects(generation=1)}
    assert id(result.scene) not in young and id(result.scene.root) not in young
    assert any(o is result.scene for o in gc.get_objects(generation=2))
    assert gc.isenabled()


def test_cycles_made_while_paused_are_still_collected():
    class Node:
        pass

    with collector_paused():
        assert not gc.isenabled()
        a, b = Node(), Node()
        a.other, b.other = b, a
        marker = id(a)
        del a, b
    assert gc.isenabled()
    gc.collect()
    assert all(id(o) != marker for o in gc.get_objects() if isinstance(o, Node))


def test_nested_pauses_and_a_frozen_caller_are_left_as_they_were():
    with collector_paused():
        with collector_paused():
            pass
        assert not gc.isenabled()
    assert gc.isenabled()
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        with collector_paused():
            pass
        assert gc.get_freeze_count() == frozen and gc.isenabled()
    finally:
        gc.unfreeze()
