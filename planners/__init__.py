"""The paper's planners: PRIEST and CrowdSurfer."""
