"""MkDocs hook: a public name of the liftoff package without a docstring is a build warning.

mkdocstrings leaves an object without a docstring out of the page and says nothing. This hook
loads the package the way the API reference does (griffe, statically, from the `python/` folder
beside mkdocs.yml, so the compiled `_core` module is read from its stub `_core.pyi`) and logs a
warning for each of these that has no docstring:

- every name in `liftoff.__all__`;
- every object a page renders with a `::: identifier` line and, for a module, every public
  member (its `__all__`), for a class every public method, property and attribute (dunder
  methods are not required).

`mkdocs build --strict` turns the warnings into a failed build.
"""

from __future__ import annotations

import logging
import re
from pathlib import Path

import griffe

PACKAGE = "liftoff"
log = logging.getLogger("mkdocs.plugins.liftoff.docstrings")
DIRECTIVE = re.compile(r"^:::\s+(\S+)", re.M)


def _resolve(path: str, modules: griffe.ModulesCollection) -> griffe.Object | None:
    """The object at a dotted path, through aliases; None if there is none."""
    head, _, rest = path.partition(".")
    if head not in modules:
        return None
    try:
        obj = modules[head][rest] if rest else modules[head]
    except (KeyError, griffe.AliasResolutionError, griffe.CyclicAliasError):
        return None
    return obj.final_target if obj.is_alias else obj


def _exported(module: griffe.Module, name: str, modules: griffe.ModulesCollection) -> griffe.Object | None:
    """What `module.name` is at run time. A name imported from a submodule of the same name
    (``from .sweep import sweep`` in the package) is followed through the import: griffe files
    the submodule under that name."""
    path = module.imports.get(name)
    return _resolve(path if path is not None else f"{module.path}.{name}", modules)


def _documented(obj: griffe.Object) -> bool:
    return bool(obj.docstring and obj.docstring.value.strip())


def undocumented(python: Path, pages: Path) -> list[str]:
    """What lacks a docstring: paths of objects of the package under `python`, shown as the
    pages under `pages` and the package's `__all__` name them."""
    loader = griffe.GriffeLoader(search_paths=[str(python)])
    package = loader.load(PACKAGE)
    loader.resolve_aliases(external=False, implicit=False)
    modules = loader.modules_collection
    missing: list[str] = []
    seen: set[str] = set()

    def check(obj: griffe.Object, name: str) -> None:
        if obj.path in seen:
            return
        seen.add(obj.path)
        if not _documented(obj):
            missing.append(name if name == obj.path else f"{name} (defined as {obj.path})")
        if obj.is_module:
            for member_name, member in obj.members.items():
                if member.is_public and not member.is_module:
                    target = _exported(obj, member_name, modules)
                    if target is not None:
                        check(target, f"{obj.path}.{member_name}")
        elif obj.is_class:
            for member_name, member in obj.members.items():
                if not member_name.startswith("_") and not member.is_alias:
                    check(member, f"{name}.{member_name}")

    for name in package.exports or ():
        target = _exported(package, name, modules)
        if target is None:
            missing.append(f"{PACKAGE}.{name} (in __all__ but not found)")
        else:
            check(target, f"{PACKAGE}.{name}")
    for page in sorted(pages.rglob("*.md")):
        for identifier in DIRECTIVE.findall(page.read_text(encoding="utf-8")):
            target = _resolve(identifier, modules)
            if target is None:
                missing.append(f"{identifier} (rendered by {page.name} but not found)")
            else:
                check(target, identifier)
    return missing


def on_pre_build(config) -> None:
    python = Path(config["config_file_path"]).resolve().parent / "python"
    for path in undocumented(python, Path(config["docs_dir"])):
        log.warning("no docstring: %s (the API reference would leave it out)", path)
