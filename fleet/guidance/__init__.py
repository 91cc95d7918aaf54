"""Onboard estimation and control laws."""

#: Control-law codes used by the compiled kernel (see scenario ``control.law``).
LAW_NONE = 0
LAW_PROPORTIONAL_ANGLE = 1
LAW_CODES = {"none": LAW_NONE, "proportional_angle": LAW_PROPORTIONAL_ANGLE}
