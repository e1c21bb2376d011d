"""The wheel is platform-tagged (py3-none-<platform>): it ships the native master
(harness/data/sleigh_master.so, built by ./build.sh for this machine) beside the FMUs.
Everything else is in pyproject.toml."""
from setuptools import setup

try:
    from setuptools.command.bdist_wheel import bdist_wheel as _bdist_wheel
except ImportError:  # setuptools < 70.1
    from wheel.bdist_wheel import bdist_wheel as _bdist_wheel


class bdist_wheel(_bdist_wheel):
    """Not pure (a compiled library inside), but no Python ABI: py3-none-<platform>."""

    def finalize_options(self) -> None:
        super().finalize_options()
        self.root_is_pure = False

    def get_tag(self) -> tuple[str, str, str]:
        _, _, platform = super().get_tag()
        return "py3", "none", platform


setup(cmdclass={"bdist_wheel": bdist_wheel})
