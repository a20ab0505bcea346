"""Scene files: YAML with units -> validated, typed Scene objects in SI. Nothing else reads scene YAML."""
from drill_twin.scene.loader import load_scene, scene_from_dict
from drill_twin.scene.model import Component, Fluid, HoleSection, Operation, Scene, WellSpec

__all__ = ["load_scene", "scene_from_dict", "Scene", "WellSpec", "HoleSection", "Component", "Fluid", "Operation"]
