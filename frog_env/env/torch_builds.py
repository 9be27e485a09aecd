"""The torch builds of the env's formulas (`torch_build`): the reward registry's formulas, the
objectives they call and the glide (`frog_env.model.glide`) run as their own code with `np`
bound to torch, as `frog_env.kernel.builds` runs the same code compiled by numba. The tensor
env (`frog_env.env.tensor`) steps with them. Importing this module imports torch.
"""

from __future__ import annotations

import ast
import inspect
import textwrap
import types

import numpy as np
import torch


def _elementwise(tensor_function, number_function):
    """`tensor_function` where an argument is a tensor (numbers joining it as tensors of its
    device and float dtype), else `number_function`."""

    def apply(*args):
        like = next((a for a in args if isinstance(a, torch.Tensor)), None)
        if like is None:
            return number_function(*args)
        dtype = like.dtype if like.is_floating_point() else torch.float64
        return tensor_function(
            *(
                a
                if isinstance(a, torch.Tensor)
                else torch.tensor(a, dtype=dtype, device=like.device)
                for a in args
            )
        )

    return apply


def uniform_truth(test) -> bool:
    """An `if` statement's test of a build: a number's truth, or a tensor's where all its
    elements agree (a formula's branch on a parameter every env shares, or every env's
    alike); elements that differ are a one-line ValueError (no branch serves them all)."""
    if not isinstance(test, torch.Tensor) or test.numel() == 1:
        return bool(test)
    if bool(test.all()) or not bool(test.any()):
        return bool(test.all())
    raise ValueError(
        "a formula's branch differs between envs (e.g. a frog of zero body drag among "
        "others): give every env the same side of it"
    )


# The numpy functions the env's formulas call, on tensors (and on plain numbers).
TORCH_NUMPY = types.SimpleNamespace(
    abs=_elementwise(torch.abs, np.abs),
    sign=_elementwise(torch.sign, np.sign),
    log1p=_elementwise(torch.log1p, np.log1p),
    maximum=_elementwise(torch.maximum, np.maximum),
    where=_elementwise(torch.where, np.where),
    uniform_truth=uniform_truth,
)
_BUILDS: dict = {}


def _np(name):
    return ast.Attribute(ast.Name("np", ast.Load()), name, ast.Load())


class _TensorBranches(ast.NodeTransformer):
    """`a if c else b` as `np.where(c, a, b)` (both sides are evaluated, elementwise), and
    an `if` statement's test through `np.uniform_truth` (one side for all envs)."""

    def visit_IfExp(self, node):
        self.generic_visit(node)
        where = ast.Call(_np("where"), [node.test, node.body, node.orelse], [])
        return ast.copy_location(where, node)

    def visit_If(self, node):
        self.generic_visit(node)
        node.test = ast.copy_location(ast.Call(_np("uniform_truth"), [node.test], []), node.test)
        return node


class _TorchModule:
    """A module whose functions are read as their torch builds."""

    def __init__(self, module):
        self._module = module

    def __getattr__(self, name):
        value = getattr(self._module, name)
        return torch_build(value) if _is_formula(value) else value


def _is_formula(value) -> bool:
    """A function of the package, plain or compiled by numba (its `py_func`)."""
    function = getattr(value, "py_func", value)
    return isinstance(function, types.FunctionType) and function.__module__.startswith("frog_env")


def torch_build(function):
    """The torch build of one of the env's formulas: its own code, run with `np` bound to
    `TORCH_NUMPY`, its conditional expressions read as `np.where`, and the formulas and
    compiled modules it calls read as their torch builds (numba's builds are told apart by
    their `py_func`); an `if` statement takes one side for all envs (`uniform_truth`)."""
    source_function = getattr(function, "py_func", function)
    if source_function in _BUILDS:
        return _BUILDS[source_function]
    namespace = {}
    for name, value in source_function.__globals__.items():
        if isinstance(value, types.ModuleType) and value.__name__.startswith("frog_env"):
            value = _TorchModule(value)
        elif _is_formula(value) and value is not function:
            value = _lazy(value)
        namespace[name] = value
    namespace["np"] = TORCH_NUMPY
    code = source_function.__code__
    tree = ast.parse(textwrap.dedent(inspect.getsource(source_function)))
    if any(isinstance(node, (ast.IfExp, ast.If)) for node in ast.walk(tree)):
        tree.body[0].decorator_list = []
        tree = ast.fix_missing_locations(_TensorBranches().visit(tree))
        module = compile(tree, source_function.__code__.co_filename, "exec")
        code = next(c for c in module.co_consts if isinstance(c, types.CodeType))
    build = types.FunctionType(code, namespace, source_function.__name__)
    namespace[source_function.__name__] = build  # a formula that calls itself, or its name
    _BUILDS[source_function] = build
    return build


def _lazy(function):
    """`torch_build(function)`, built at its first call."""

    def call(*args):
        return torch_build(function)(*args)

    return call
