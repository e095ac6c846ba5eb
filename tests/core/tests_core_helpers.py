"""Shared constants of the core tests (not a test module)."""

from __future__ import annotations

from pathlib import Path

PALETTE = Path(__file__).parent / "palettes" / "btcpp_tutorials.xml"

#: Files that BT.CPP only loads together with others (registerBehaviorTreeFromFile), as its examples do.
COMPANIONS = {
    "t07_load_multiple_xml_0.xml": ["t07_load_multiple_xml_1.xml", "t07_load_multiple_xml_2.xml"],
    "t14_subtree_model_1.xml": ["t14_subtree_model_0.xml"],
}
