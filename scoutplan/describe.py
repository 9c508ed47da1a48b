"""What each plugin offers: a one-line description and its options with their defaults,
read from the plugins themselves (options dataclasses, signatures, NumPy docstrings), for
``scoutplan list followers`` and ``scoutplan list methods``."""

from __future__ import annotations

import dataclasses
import inspect
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

__all__ = ["OptionInfo", "PluginInfo", "describe_followers", "describe_methods",
           "describe_scout_options", "format_options", "format_plugins"]

_MISSING = object()


@dataclass(frozen=True)
class OptionInfo:
    """One option: its name, default (``_MISSING`` when required) and a one-line text."""

    name: str
    default: Any
    description: str


@dataclass(frozen=True)
class PluginInfo:
    """A registered plugin: name, one-line description, options."""

    name: str
    summary: str
    options: tuple[OptionInfo, ...]


_ABBREVIATIONS = ("al.", "eq.", "e.g.", "i.e.", "cf.", "vs.", "Fig.", "Sec.", "Prop.", "Cor.")


def _first_sentence(text: str, limit: int = 80) -> str:
    """The first sentence of ``text`` (a full stop before a capital, not after an
    abbreviation such as "et al."), cut to ``limit`` characters."""
    text = " ".join(text.split())
    for m in re.finditer(r"\.(?=\s+[A-Z(\"`]|$)", text):
        if not text[: m.end()].endswith(_ABBREVIATIONS):
            text = text[: m.end()]
            break
    return text if len(text) <= limit else text[: limit - 1].rstrip() + "…"


def summary_of(obj: Any) -> str:
    """First sentence of ``obj``'s docstring ('' if none)."""
    doc = inspect.getdoc(obj) or ""
    para = doc.split("\n\n")[0]
    return _first_sentence(para)


def docstring_fields(cls: type) -> dict[str, str]:
    """Field name -> first sentence of its text in the NumPy-style "Attributes" or
    "Parameters" sections of ``cls`` and its bases (the nearest class wins)."""
    out: dict[str, str] = {}
    for klass in reversed(inspect.getmro(cls)):
        doc = inspect.cleandoc(klass.__dict__.get("__doc__") or "")
        lines = doc.splitlines()
        i = 0
        while i < len(lines) - 1:
            header = lines[i].strip()
            if header in ("Attributes", "Parameters") and set(lines[i + 1].strip()) == {"-"}:
                i += 2
                name, text = None, []
                while i < len(lines):
                    line = lines[i]
                    if i + 1 < len(lines) and lines[i + 1].strip() and \
                            set(lines[i + 1].strip()) == {"-"} and not line.startswith(" "):
                        break  # the next section's header
                    m = re.match(r"^(\w+(?:\s*,\s*\w+)*)\s*:", line)
                    if m:  # "name : type", or "a, b : type" for fields sharing a text
                        if name and text:
                            for n in name:
                                out[n] = _first_sentence(" ".join(text))
                        name, text = [n.strip() for n in m.group(1).split(",")], []
                    elif line.startswith(" ") and name:
                        text.append(line.strip())
                    i += 1
                if name and text:
                    for n in name:
                        out[n] = _first_sentence(" ".join(text))
                continue
            i += 1
    return out


def _dataclass_options(cls: type, values: Any = None) -> tuple[OptionInfo, ...]:
    texts = docstring_fields(cls)
    opts = []
    for f in dataclasses.fields(cls):
        if f.name.startswith("_") or not f.init:
            continue
        if values is not None and hasattr(values, f.name):
            default = getattr(values, f.name)
        elif f.default is not dataclasses.MISSING:
            default = f.default
        elif f.default_factory is not dataclasses.MISSING:
            default = f.default_factory()
        else:
            default = _MISSING
        opts.append(OptionInfo(f.name, default, texts.get(f.name, "")))
    return tuple(opts)


def _signature_options(factory: Callable[..., Any], instance: Any = None
                       ) -> tuple[OptionInfo, ...]:
    target = factory.__init__ if inspect.isclass(factory) else factory
    try:
        params = inspect.signature(target).parameters
    except (TypeError, ValueError):
        return ()
    texts = docstring_fields(factory) if inspect.isclass(factory) else {}
    opts = []
    for p in params.values():
        if p.name == "self" or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        default = p.default if p.default is not p.empty else _MISSING
        if instance is not None and hasattr(instance, p.name):
            default = getattr(instance, p.name)
        opts.append(OptionInfo(p.name, default, texts.get(p.name, "")))
    return tuple(opts)


def describe_followers() -> list[PluginInfo]:
    """Every registered follower with its options (an options dataclass, else the
    factory's keyword arguments) and defaults."""
    from scoutplan.followers import _resolve, list_followers

    out = []
    for name in list_followers():
        try:
            factory = _resolve(name)
        except Exception as e:  # a plugin that fails to load is listed, not fatal
            out.append(PluginInfo(name, f"(cannot be loaded: {' '.join(str(e).split())})", ()))
            continue
        options_class = getattr(factory, "options_class", None)
        if options_class is not None and dataclasses.is_dataclass(options_class):
            opts = _dataclass_options(options_class)
        else:
            opts = _signature_options(factory)
        out.append(PluginInfo(name, summary_of(factory), opts))
    return out


def describe_methods() -> list[PluginInfo]:
    """Every scout method: the built-in gains with the settings their factories give the
    gain (a preset such as ``path_aware_eq7`` shows its own values), and the registered
    and installed (entry point ``scoutplan.methods``) policy plug-ins with the options
    their factories take."""
    from scoutplan.scout.gains import _METHODS
    from scoutplan.scout.policy import _POLICIES, _resolve, list_methods

    out = []
    for name in list_methods():
        if name not in _METHODS and name in _POLICIES:
            out.append(_describe_policy(name, _resolve))
            continue
        factory = _METHODS[name]
        try:
            instance = factory()
        except Exception as e:
            out.append(PluginInfo(name, f"(cannot be built: {' '.join(str(e).split())})", ()))
            continue
        cls = type(instance)
        summary = summary_of(cls)
        if not (inspect.isclass(factory) or getattr(factory, "late_class", False)):
            summary = f"[a preset of {getattr(cls, 'name', cls.__name__)}] {summary}"
        options = _signature_options(cls, instance)
        if getattr(factory, "late_class", False):  # only what the method takes
            from scoutplan.scout.gains import gain_parameters

            takes = set(gain_parameters(name))
            options = tuple(o for o in options if o.name in takes)
        out.append(PluginInfo(name, summary, options))
    return out


def _describe_policy(name: str, resolve: Callable[[str], Any]) -> PluginInfo:
    """A policy plug-in's line: ``[plug-in]`` and its summary, its factory's options."""
    try:
        factory = resolve(name)
    except Exception as e:  # a plug-in that fails to load is listed, not fatal
        return PluginInfo(name, f"[plug-in] (cannot be loaded: {' '.join(str(e).split())})",
                          ())
    kind = "built-in" if getattr(factory, "__module__", "").startswith("scoutplan.") else "plug-in"
    return PluginInfo(name, f"[{kind}] {summary_of(factory)}".rstrip(),
                      _signature_options(factory))


def describe_scout_options() -> tuple[OptionInfo, ...]:
    """The flat scout options (``--scout-option KEY=VALUE``, a sweep's
    ``scout_options``), every method's, with their defaults."""
    from scoutplan.core.episode import _CONFIG_FIELDS, ScoutConfig

    default = ScoutConfig()
    opts = []
    for key, (group, field) in _CONFIG_FIELDS.items():
        part = getattr(default, group)
        texts = docstring_fields(type(part))
        opts.append(OptionInfo(key, getattr(part, field), texts.get(field, "")))
    texts = docstring_fields(ScoutConfig)
    for f in dataclasses.fields(ScoutConfig):
        if f.name in ("motion", "camera", "tree"):
            continue
        opts.append(OptionInfo(f.name, getattr(default, f.name), texts.get(f.name, "")))
    return tuple(opts)


def _show(v: Any) -> str:
    if v is _MISSING:
        return "(required)"
    if isinstance(v, float) and math.isinf(v):
        return "inf" if v > 0 else "-inf"
    return repr(v) if isinstance(v, str) else str(v)


def format_plugins(plugins: list[PluginInfo]) -> list[str]:
    """Lines for the command line: ``name  summary``, then one indented line per option
    (``name = default  description``)."""
    lines = []
    for p in plugins:
        lines.append(f"{p.name}  {p.summary}".rstrip())
        lines.extend(format_options(p.options))
    return lines


def format_options(options: tuple[OptionInfo, ...], indent: str = "    ") -> list[str]:
    """One line per option: ``name = default  description``."""
    if not options:
        return [f"{indent}(no options)"]
    width = max(len(f"{o.name} = {_show(o.default)}") for o in options)
    return [f"{indent}{f'{o.name} = {_show(o.default)}':<{width}}  {o.description}".rstrip()
            for o in options]
