"""The skill leaves of the task trees, one node per file (BehaviorTree.CPP style), each with an XML example.

Every leaf derives from `skills.leaf.SkillLeaf` and declares its ports on the class; `skills.nodes` registers them.
"""
