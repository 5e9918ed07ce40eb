"""`usvmission bridge`'s options for several boats: a plan each by system id, one for every boat, refusals."""

from __future__ import annotations

import pytest

from usvmission.cli.bridge import plans_by_sysid
from usvmission.cli.main import main
from usvmission.errors import InputError


def test_a_plan_each_boat_by_sysid_and_one_for_every_boat() -> None:
    assert plans_by_sysid(["1:a.plan", "2:/abs/b.plan", "every.plan"]) == {1: "a.plan", 2: "/abs/b.plan",
                                                                            None: "every.plan"}
    assert plans_by_sysid(["out/fleet:x.plan"]) == {None: "out/fleet:x.plan"}  # a colon in a path is not an id
    assert plans_by_sysid(None) == {}


@pytest.mark.parametrize("plans, needle", [
    (["0:a.plan"], "the system id must be 1 to 255"),
    (["256:a.plan"], "the system id must be 1 to 255"),
    (["2:a.plan", "2:b.plan"], "vehicle 2 has a plan already (a.plan)"),
    (["a.plan", "b.plan"], "every vehicle has a plan already (a.plan)"),
])
def test_bad_plans_are_refused_naming_the_option(plans: list[str], needle: str) -> None:
    with pytest.raises(InputError, match=needle.replace("(", r"\(").replace(")", r"\)")):
        plans_by_sysid(plans)


def test_the_bridge_refuses_two_plans_for_one_boat_in_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["bridge", "--connect", "udpin:127.0.0.1:0", "--no-local", "--plan", "3:a.plan", "--plan", "3:b.plan"])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 1 and len(err) == 1 and "vehicle 3 has a plan already" in err[0], err
