"""Packs the pure-Python files with the extension CMake built (HRCSIM_BUILD_DIR, default ../build)."""
import glob
import os
import shutil

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = os.path.dirname(os.path.abspath(__file__))
BUILT = os.path.join(os.environ.get("HRCSIM_BUILD_DIR", os.path.join(HERE, "..", "build")), "python", "hrcsim")


class BuildWithExtension(build_py):
    def run(self):
        super().run()
        extensions = glob.glob(os.path.join(BUILT, "_hrcsim*.so"))
        if not extensions:
            raise SystemExit(f"hrcsim: no compiled extension in {BUILT}; run bash scripts/setup.sh first")
        target = os.path.join(self.build_lib, "hrcsim")
        os.makedirs(target, exist_ok=True)
        for extension in extensions:
            shutil.copy2(extension, target)


class BinaryDistribution(Distribution):
    def has_ext_modules(self):  # a platform wheel: it carries a compiled extension
        return True


setup(
    packages=["hrcsim"],
    package_data={"hrcsim": ["*.pyi", "py.typed"]},
    cmdclass={"build_py": BuildWithExtension},
    distclass=BinaryDistribution,
    zip_safe=False,
)
