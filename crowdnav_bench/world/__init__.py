"""World model: schema dataclasses, file loader and validation, PEDSIM importer, geometry."""
