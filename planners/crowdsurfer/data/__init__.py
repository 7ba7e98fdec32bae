"""CrowdSurfer's expert data: collection (`collect`) and loading for training (`dataset`)."""
