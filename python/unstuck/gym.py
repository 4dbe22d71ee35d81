"""The Gymnasium side of unstuck in one module: the wrappers of `unstuck.wrappers`
(`UnstuckWrapper`, `UnstuckVectorWrapper`) and the forager envs of `unstuck.envs`
(`ForagerEnv`, `ForagerVectorEnv`, registered as ``unstuck/Forager-v0``).

An alias kept for code written against it: new code imports from `unstuck.wrappers` and
`unstuck.envs`. Needs Gymnasium (``pip install "unstuck[gym]"``).
"""

from .envs import ForagerEnv, ForagerVectorEnv
from .wrappers import UnstuckVectorWrapper, UnstuckWrapper

__all__ = ["ForagerEnv", "ForagerVectorEnv", "UnstuckVectorWrapper", "UnstuckWrapper"]
