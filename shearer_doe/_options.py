"""Option names shared by the library and the command line (layer 0: no heavy imports, so
``shearer-doe --help`` starts fast)."""

GOALS = ("smaller", "larger", "nominal")
POOL_RULES = ("none", "ms-below-error", "f-below-2", "pool-half", "manual")
SN_KINDS = ("smaller", "larger", "nominal", "nominal-adjusted", "variance")
