# Used by catkin_python_setup() only; do not run it by hand.
from catkin_pkg.python_setup import generate_distutils_setup
from setuptools import setup

setup(**generate_distutils_setup(packages=["safety_pipeline", "safety_pipeline.core",
                                           "safety_pipeline.nodes", "safety_pipeline.sim",
                                           "safety_pipeline.tools"],
                                 package_dir={"": "src"}))
