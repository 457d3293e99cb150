"""Settings shared by every test folder (tests/ and each plugin's tests/), and the suite's
``--kernel-variants`` report (docs/testing.md)."""

import collections
import os
import resource

import pytest
from hypothesis import settings

# Tests are never timed (benchmarks are, in benchmarks/): hypothesis' default 200 ms deadline per example
# only measures how busy the machine is. A test that promises a time sets its own (tests/test_fuzz.py).
settings.register_profile("grainsim", deadline=None)
settings.load_profile("grainsim")

# The cold-start helper (grainsim.kernel.warmup) moves part of a new kernel's compilation to the other
# core; in the suite both cores already run tests, and a helper that loses the race to a function
# compiles it a second time. tests/test_kernel_warmup.py switches it back on where it tests it.
os.environ.setdefault("GRAINSIM_NO_WARMUP", "1")


def pytest_collection_modifyitems(items):
    """The suite runs on every core (pytest-xdist, ``--dist loadgroup`` in pyproject.toml): a test
    without an ``xdist_group`` mark joins the group of its file, so that a file's module-scoped
    fixtures (simulations and the kernels they compile) are built by one worker only; a mark
    puts files together (tests/sweeps: the timed tests that start sweeps of several processes)."""
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))


def pytest_addoption(parser):
    parser.addoption("--kernel-variants", action="store_true",
                     help="after the run, list each kernel variant the tests compiled and the test files that "
                          "loaded it, with the CPU seconds of each file (in one process: with -n 0)")


def describe(models, touch, profile=False, parallel=False, dimensions=2) -> str:
    """A kernel variant in words: dimensions, models in id order with their non-default laws, options."""
    names = []
    for model in models:
        chosen = sorted({target.rpartition(":")[2].removeprefix(role).strip("_")
                         for role, target in model.functions.items()} - {""})
        names.append(model.name + (f"({', '.join(chosen)})" if chosen else ""))
    options = [flag for flag, on in (("profile", profile), ("parallel", parallel)) if on]
    return f"{dimensions}D {' + '.join(names)} touch={touch}" + "".join(f" {o}" for o in options)


class KernelVariants:
    """Records which test file loads which kernel variant and the CPU each file takes (children included)."""

    def __init__(self):
        self.files = collections.defaultdict(set)
        self.cpu = collections.Counter()
        self.current = None

    def install(self):
        from grainsim import simulation
        from grainsim.kernel import codegen, warmup

        load = codegen.load_kernel

        def recorded(models, touch, profile=False, parallel=False, dimensions=2):
            self.files[describe(models, touch, profile, parallel, dimensions)].add(self.current)
            return load(models, touch, profile, parallel, dimensions)

        for module in (codegen, simulation, warmup):
            setattr(module, "load_kernel", recorded)

    @staticmethod
    def _seconds():
        own, children = (resource.getrusage(who) for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
        return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime

    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_protocol(self, item, nextitem):
        self.current = item.nodeid.split("::")[0]
        start = self._seconds()
        yield
        self.cpu[self.current] += self._seconds() - start

    def pytest_terminal_summary(self, terminalreporter):
        write = terminalreporter.write_line
        terminalreporter.section("kernel variants, in the order the suite first loads them, and the test files that load each")
        for variant, files in self.files.items():
            write(f"{variant}: {', '.join(sorted(files))}")
        terminalreporter.section("CPU seconds per test file (children included)")
        for name, seconds in self.cpu.most_common():
            write(f"{seconds:8.1f}  {name}")


def pytest_configure(config):
    if config.getoption("--kernel-variants"):
        report = KernelVariants()
        report.install()
        config.pluginmanager.register(report, "kernel-variants")
