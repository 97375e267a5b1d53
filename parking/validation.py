"""pydantic's validation errors as the project's one-line messages.

Not a section of the paper: the checks its inputs get. The lot file's schema
(:mod:`parking.lot.model`) and the configurations (:mod:`parking.config`) are
declared with pydantic, whose ``ValidationError`` lists every problem over
several lines. The project's rule is one line that names the problem: each
caller names where the first error lies (``slot 5: 'kind'``,
``PlannerConfig.heuristic``) and :func:`reason` says what is wrong with it.
"""

from __future__ import annotations

#: How a type error names the type a value should have.
TYPE_NAMES = {"float_type": "a number", "int_type": "an integer", "string_type": "a string",
              "bool_type": "true or false", "list_type": "a list", "model_type": "a table", "dict_type": "a table",
              "model_attributes_type": "a table"}
_SIGNS = {"greater_than": ">", "greater_than_equal": ">=", "less_than": "<", "less_than_equal": "<="}
_BOUNDS = {"greater_than": "gt", "greater_than_equal": "ge", "less_than": "lt", "less_than_equal": "le"}


def shown(value) -> str:
    """``repr(value)``, cut to 60 characters."""
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def reason(error: dict) -> str:
    """What is wrong with the value of one pydantic error (``exc.errors()[0]``), for instance
    ``must be one of a, b; got 'c'`` or ``must be positive, got -1.0``; the caller puts the
    name of the value in front."""
    kind, value, ctx = error["type"], error.get("input"), error.get("ctx", {})
    got = shown(value)
    if kind == "literal_error":
        options = ctx["expected"].replace("'", "").replace(" or ", ", ")
        return f"must be one of {options}; got {got}"
    if kind in ("too_short", "too_long"):
        return f"must be a list of {ctx.get('min_length', ctx.get('max_length'))} numbers, got {got}"
    if kind == "greater_than" and ctx.get("gt") == 0:
        return f"must be positive, got {got}"
    if kind in _SIGNS:
        return f"must be {_SIGNS[kind]} {ctx[_BOUNDS[kind]]:g}, got {got}"
    if kind == "finite_number":
        return f"must be finite, got {got}"
    if kind == "float_type" and isinstance(value, int) and not isinstance(value, bool):
        return f"is too large a number, got an integer of {len(str(value))} digits"
    if kind in TYPE_NAMES:
        return f"must be {TYPE_NAMES[kind]}, got {got}"
    if kind in ("dataclass_exact_type", "dataclass_type", "is_instance_of"):
        return f"must be a {ctx.get('class_name', ctx.get('class'))}, got {got}"
    return f"is not valid ({error['msg']}), got {got}"
