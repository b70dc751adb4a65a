"""The URDF carries no world link: the HAT is the root of the tree."""

from __future__ import annotations

import pytest

from hsi_pin import ModelError, body_parameters, load_walker, to_urdf


def test_world_link_fixed_to_hat_is_rejected():
    text = to_urdf(body_parameters(80.0, 1.75)).replace(
        '  <link name="hat">',
        '  <link name="world"/>\n  <joint name="world_joint" type="fixed">'
        '<parent link="world"/><child link="hat"/></joint>\n  <link name="hat">', 1)
    with pytest.raises(ModelError, match=r"root link is 'world', expected 'hat'"):
        load_walker(text)


def test_prismatic_joint_is_named_in_words():
    text = to_urdf(body_parameters(80.0, 1.75)).replace(
        '<joint name="knee_l" type="revolute">', '<joint name="knee_l" type="prismatic">', 1)
    with pytest.raises(ModelError, match=r"'knee_l' is prismatic"):
        load_walker(text)
