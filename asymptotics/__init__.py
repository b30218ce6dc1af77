"""The critical parabolic-cylinder equation of the truss at the critical unloading rate."""

__all__: list[str] = []
