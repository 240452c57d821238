"""Deprecated: `hydftc.compiler.handles` (pass-by-reference is called a handle since 0.2.0)."""

from hydftc.core.deprecation import renamed_attributes

__getattr__ = renamed_attributes(__name__, {
    "by_reference": "hydftc.compiler.handles:by_handle",
    "Reference": "hydftc.compiler.handles:Handle",
    "ReferenceType": "hydftc.compiler.handles:HandleType",
})
