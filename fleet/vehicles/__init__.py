"""Vehicle motion models."""

#: Motion-model codes used by the compiled kernel (see scenario ``model``).
MODEL_BASIC = 0
MODEL_EXTENDED = 1
MODEL_PASSIVE = 2
MODEL_CODES = {"basic": MODEL_BASIC, "extended": MODEL_EXTENDED, "passive": MODEL_PASSIVE}
