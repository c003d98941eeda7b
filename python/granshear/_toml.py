"""A small TOML writer for configuration dictionaries (Simulation(config: dict)).

The dictionary has the shape of a configuration file (docs/configuration.md): tables are dicts
("system", "output", "engine", "meta"; a dict inside one of them is a sub-table, e.g.
system["diameter_distribution"]), the stages a list of dicts under "stage" (the file's [[stage]]
array of tables; likewise "species"). Values: bool, int, float, str, and lists of those. The
text is then validated by the same code as `granshear run` reads a file with.
"""
import math

__all__ = ["dumps"]


def _string(s: str) -> str:
    out = ['"']
    for ch in s:
        o = ord(ch)
        if ch == '"':
            out.append('\\"')
        elif ch == "\\":
            out.append("\\\\")
        elif ch == "\n":
            out.append("\\n")
        elif ch == "\t":
            out.append("\\t")
        elif o < 0x20 or o == 0x7F:
            out.append("\\u%04x" % o)
        else:
            out.append(ch)
    out.append('"')
    return "".join(out)


def _key(k) -> str:
    k = str(k)
    if k and all(c.isalnum() or c in "_-" for c in k):
        return k
    return _string(k)


def _value(v, where: str) -> str:
    # numpy scalars behave like Python numbers
    if hasattr(v, "item") and not isinstance(v, (list, tuple, dict, str)):
        try:
            v = v.item()
        except (TypeError, ValueError):
            pass
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return _string(v)
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x, where) for x in v) + "]"
    raise ValueError(f"config: {where} = {v!r} has type {type(v).__name__}; allowed: bool, int, "
                     "float, str or a list of them")


def _table(d: dict, prefix: str, header: str, nested: bool = True) -> list[str]:
    """The lines of table `header` and, after them, of its sub-tables (one level, as
    [system.diameter_distribution] of a mixture, docs/mixtures.md)."""
    lines, subtables = [header], []
    for k, v in d.items():
        if isinstance(v, dict):
            if not nested:
                raise ValueError(f"config: {prefix}.{k} is a table nested in [{prefix}]; "
                                 "configurations have at most two levels of tables "
                                 "(docs/configuration.md)")
            subtables += _table(v, f"{prefix}.{k}", f"[{prefix}.{_key(k)}]", nested=False)
            continue
        lines.append(f"{_key(k)} = {_value(v, f'{prefix}.{k}')}")
    lines.append("")
    return lines + subtables


def dumps(config: dict) -> str:
    """TOML text of a configuration dictionary."""
    if not isinstance(config, dict):
        raise ValueError(f"config: the configuration must be a dict, got {type(config).__name__}")
    top, tables, arrays = [], [], []
    for k, v in config.items():
        if isinstance(v, dict):
            tables += _table(v, str(k), f"[{_key(k)}]")
        elif isinstance(v, (list, tuple)) and v and all(isinstance(x, dict) for x in v):
            for i, x in enumerate(v):
                arrays += _table(x, f"{k}[{i}]", f"[[{_key(k)}]]", nested=False)
        else:
            top.append(f"{_key(k)} = {_value(v, str(k))}")
    return "\n".join(top + [""] + tables + arrays) + "\n"
