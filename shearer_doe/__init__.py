"""shearer-doe: orthogonal experiments on the walking unit of a coal shearer."""

__version__ = "0.1.0"
