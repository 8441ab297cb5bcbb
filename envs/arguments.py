"""Env arguments written once: a task's constructor, the env kind's own keywords and :class:`FlightOptions`.

An env class bound to a task class (``class HoverEnv(SingleUAVEnv, task=HoverTask)``)
takes the task's arguments (positionally or by name) followed by the env
kind's keywords and the fields of :class:`~formation_gym.envs.core.FlightOptions`;
nothing is repeated: the env's ``__init__`` signature (what ``help()`` and
``inspect.signature`` show) is composed from those three sources.
"""

from __future__ import annotations

import dataclasses
import inspect
from collections.abc import Callable
from typing import Any

from formation_gym.envs.core import FlightOptions
from formation_gym.envs.task import Task

#: The names of the :class:`FlightOptions` fields, in order.
OPTION_NAMES = tuple(field.name for field in dataclasses.fields(FlightOptions))


def flight_options(env_name: str, options: dict[str, Any]) -> FlightOptions:
    """The :class:`FlightOptions` of these keyword arguments.

    Raises:
        TypeError: A keyword that is not an argument of the env, naming it and the env's arguments.
    """
    unknown = sorted(set(options) - set(OPTION_NAMES))
    if unknown:
        raise TypeError(f"{env_name}() got unexpected keyword argument(s) {unknown}; its flight options are {list(OPTION_NAMES)}")
    return FlightOptions(**options)


def option_parameters() -> list[inspect.Parameter]:
    """The :class:`FlightOptions` fields as keyword-only parameters with their defaults and annotations."""
    return [
        inspect.Parameter(field.name, inspect.Parameter.KEYWORD_ONLY, default=field.default, annotation=field.type)
        for field in dataclasses.fields(FlightOptions)
    ]


def describe_options(init: Callable[..., None]) -> None:
    """Give an env kind's ``__init__(self, task, *, <own keywords>, **options)`` its full signature: ``self``,
    ``task``, its own keyword-only parameters, then the flight options."""
    parameters = list(inspect.signature(init).parameters.values())
    own = [parameter for parameter in parameters if parameter.kind is inspect.Parameter.KEYWORD_ONLY]
    init.__signature__ = inspect.Signature([*parameters[:2], *own, *option_parameters()])  # type: ignore[attr-defined]


def split_task_arguments(task_class: type[Task], kwargs: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any]]:
    """``kwargs`` split into the task's constructor keywords and the rest (the env kind's and the flight options)."""
    names = inspect.signature(task_class).parameters
    task_kwargs = {name: value for name, value in kwargs.items() if name in names}
    return task_kwargs, {name: value for name, value in kwargs.items() if name not in names}


def bind_task(env_class: type, task_class: type[Task], kind_init: Callable[..., None]) -> None:
    """Make ``env_class`` take ``task_class``'s arguments in place of a task (module docstring).

    Its ``__init__(*args, **kwargs)`` builds ``task_class(*args, **<the task's keywords>)`` and passes the
    rest of the keywords to the env kind's ``kind_init`` (whose signature :func:`describe_options` gave).
    """
    task_parameters = [
        parameter.replace(kind=inspect.Parameter.POSITIONAL_OR_KEYWORD)
        if parameter.kind is inspect.Parameter.POSITIONAL_ONLY else parameter
        for parameter in list(inspect.signature(task_class).parameters.values())
    ]

    def __init__(self, *args: Any, **kwargs: Any) -> None:
        self._remember(args, kwargs)
        task_kwargs, rest = split_task_arguments(task_class, kwargs)
        kind_init(self, task_class(*args, **task_kwargs), **rest)

    self_parameter, _task, *rest = inspect.signature(kind_init).parameters.values()
    __init__.__signature__ = inspect.Signature([self_parameter, *task_parameters, *rest])  # type: ignore[attr-defined]
    __init__.__qualname__ = f"{env_class.__qualname__}.__init__"
    __init__.__doc__ = f"Build a {task_class.__name__} from the task's arguments and fly it; the other keywords as the env kind."
    env_class.__init__ = __init__
    env_class.task_class = task_class
