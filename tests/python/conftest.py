"""Shared fixtures of the Python tests: the source tree, the handsim executable, and the
package under test (PYTHONPATH=build/python, set by ctest)."""

import os
import pathlib

import pytest


def pytest_addoption(parser):
    parser.addoption("--handsim", required=True, help="the handsim executable")
    parser.addoption("--source", required=True, help="the source tree")


@pytest.fixture(scope="session")
def handsim_exe(request):
    return os.path.abspath(request.config.getoption("--handsim"))


@pytest.fixture(scope="session")
def source(request):
    return pathlib.Path(request.config.getoption("--source")).resolve()
