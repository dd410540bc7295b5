"""Gymnasium tasks whose action is the next contact (registered on ``import mc_gym``)."""

__all__: list[str] = []
