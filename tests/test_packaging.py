"""Packaging: the licence pyproject declares, py.typed markers shipped as package data, one version everywhere."""

import pathlib
import tomllib
from importlib import metadata

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
PACKAGES = ("hinfdesign", "allocation", "studies")


def test_license_file_matches_the_declared_licence():
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["license"]["text"]
    text = (ROOT / "LICENSE").read_text()
    assert declared == "BSD-3-Clause" and text.startswith("BSD 3-Clause License") and "jointdesign developers" in text


@pytest.mark.parametrize("package", PACKAGES)
def test_each_package_is_typed_and_versioned(package):
    package_data = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]["package-data"]
    assert (ROOT / package / "py.typed").is_file() and "py.typed" in package_data[package]
    module = __import__(package)
    try:
        expected = metadata.version("jointdesign")
    except metadata.PackageNotFoundError:
        expected = "0+unknown"
    assert module.__version__ == expected
