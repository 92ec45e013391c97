"""The specs wing's exports: each public name is the object its module defines, never a submodule."""

import importlib
import types

import hinfdesign.specs as specs


def test_every_export_is_its_modules_object_after_all_submodules_load():
    for module in ("design_model", "interval_margin", "tracking", "anchors"):
        importlib.import_module(f"hinfdesign.specs.{module}")
    for name in specs.__all__:
        value = getattr(specs, name)
        assert not isinstance(value, types.ModuleType), name
        assert name in importlib.import_module(specs._EXPORTS[name]).__all__
