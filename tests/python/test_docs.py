"""Every public function, class, method and property of the module has a docstring of its own
(not only the signature pybind11 writes), and the ones that take or give physical quantities
name their units."""
import inspect

import exorehab


def own_text(doc, name):
    """The docstring without pybind11's signature lines ("name(arg: type, ...) -> type")."""
    lines = [line for line in (doc or "").splitlines()
             if not line.startswith(f"{name}(") and not line.strip().startswith("Overloaded")]
    return "\n".join(lines).strip()


def test_everything_public_has_a_docstring():
    assert "SI units" in exorehab.__doc__
    missing = []
    for name in (n for n in dir(exorehab) if not n.startswith("_")):
        item = getattr(exorehab, name)
        if isinstance(item, str):  # __version__-like data
            continue
        if not own_text(item.__doc__, name):
            missing.append(name)
        if not inspect.isclass(item):
            continue
        for member_name, member in inspect.getmembers(item):
            if member_name.startswith("_") and member_name != "__init__":
                continue
            if member_name == "__init__" and item.__init__ is object.__init__:
                continue
            if isinstance(member, (list, str)):
                # Class data: named in the class's docstring.
                if f"{name}.{member_name}" not in item.__doc__:
                    missing.append(f"{name}.{member_name}")
                continue
            if callable(member) and "Initialize self" in (member.__doc__ or ""):
                continue  # no constructor from Python (made by a function)
            if not own_text(member.__doc__, member_name):
                missing.append(f"{name}.{member_name}")
    assert not missing, f"no docstring: {missing}"


def test_units_are_named():
    for item, unit in ((exorehab.plan, "[rad/s]"), (exorehab.Plan.time, "[s]"),
                       (exorehab.Plan.band, "[rad/s]"), (exorehab.Plan.cost, "[m^2 s]"),
                       (exorehab.generate_model, "[kg]"), (exorehab.nominal_gait, "[s]"),
                       (exorehab.Gait.configurations, "[rad]"), (exorehab.walk, "[N]"),
                       (exorehab.Simulation, "[N m]"), (exorehab.run_campaign, "[units"),
                       (exorehab.Simulation.observation_keys, "[rad/s]")):
        text = item if isinstance(item, str) else item.__doc__
        assert unit in text, f"{item} does not name {unit}"
