"""Signatures for the compiled functions: ``inspect.signature`` and ``help()`` on them.

nanobind's functions and methods carry their signature as text (``__nb_signature__``, what the
stub is made from) but no ``__signature__`` or ``__text_signature__``, and their types are
immutable, so ``inspect.signature`` fails on them. Here each public method of the compiled
classes becomes a thin Python function with the compiled one's signature, name and docstring
(``__wrapped__`` is the compiled one), and each class gets the signature of its constructor.
The wrapper passes its arguments on untouched: the checks, the errors and the results are the
compiled code's.
"""

from __future__ import annotations

import ast
import functools
import inspect
from typing import Any, Optional


class _Default:
    """A default value shown as its source text (an expression the signature cannot hold)."""

    def __init__(self, text: str):
        self.text = text

    def __repr__(self) -> str:
        return self.text


def parse(text: str) -> Optional[inspect.Signature]:
    """The inspect.Signature of one ``def name(...) -> type`` line of nanobind's signature text
    (decorator lines before it are skipped), or None if it does not parse."""
    lines = [line for line in text.splitlines() if line.startswith("def ")]
    if not lines:
        return None
    try:
        node = ast.parse(lines[-1] + ": ...").body[0]
    except SyntaxError:
        return None
    assert isinstance(node, ast.FunctionDef)
    a = node.args

    def annotation(n):
        return inspect.Parameter.empty if n is None else ast.unparse(n)

    def default(n):
        if n is None:
            return inspect.Parameter.empty
        source = ast.unparse(n)
        try:
            return ast.literal_eval(n)
        except ValueError:
            return _Default(source)

    params = []
    positional = a.posonlyargs + a.args
    defaults = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
    for i, (arg, d) in enumerate(zip(positional, defaults)):
        kind = (inspect.Parameter.POSITIONAL_ONLY if i < len(a.posonlyargs)
                else inspect.Parameter.POSITIONAL_OR_KEYWORD)
        params.append(inspect.Parameter(arg.arg, kind, default=default(d),
                                        annotation=annotation(arg.annotation)))
    if a.vararg is not None:
        params.append(inspect.Parameter(a.vararg.arg, inspect.Parameter.VAR_POSITIONAL,
                                        annotation=annotation(a.vararg.annotation)))
    for arg, d in zip(a.kwonlyargs, a.kw_defaults):
        params.append(inspect.Parameter(arg.arg, inspect.Parameter.KEYWORD_ONLY,
                                        default=default(d),
                                        annotation=annotation(arg.annotation)))
    if a.kwarg is not None:
        params.append(inspect.Parameter(a.kwarg.arg, inspect.Parameter.VAR_KEYWORD,
                                        annotation=annotation(a.kwarg.annotation)))
    returns = inspect.Signature.empty if node.returns is None else ast.unparse(node.returns)
    return inspect.Signature(params, return_annotation=returns)


def signature_of(compiled: Any) -> Optional[inspect.Signature]:
    """The signature of a compiled function (its first overload's)."""
    overloads = getattr(compiled, "__nb_signature__", None)
    if not overloads:
        return None
    return parse(overloads[0][0])


def _wrapper(compiled: Any, signature: inspect.Signature, static: bool):
    @functools.wraps(compiled)
    def call(*args, **kwargs):
        return compiled(*args, **kwargs)

    call.__signature__ = signature
    call.__wrapped__ = compiled
    return staticmethod(call) if static else call


def add_signatures(cls: type) -> None:
    """Gives `cls` its constructor's signature and each of its public methods (and static
    methods) a Python wrapper with the compiled one's signature."""
    init = cls.__dict__.get("__init__")
    sig = signature_of(init) if init is not None else None
    if sig is not None:
        params = list(sig.parameters.values())[1:]  # without self
        cls.__signature__ = sig.replace(parameters=params, return_annotation=cls.__name__)
    for name, member in list(vars(cls).items()):
        if name.startswith("_") and name != "__replace__":
            continue
        # nanobind's methods are nb_method objects (bound to the instance on access), its
        # static methods nb_func objects; properties stay as they are.
        kind = type(member).__name__
        if kind not in ("nb_func", "nb_method"):
            continue
        sig = signature_of(member)
        if sig is not None:
            setattr(cls, name, _wrapper(member, sig, static=kind == "nb_func"))


def function(compiled: Any):
    """A module-level compiled function as a Python function with its signature."""
    sig = signature_of(compiled)
    if sig is None:
        return compiled
    return _wrapper(compiled, sig, False)
