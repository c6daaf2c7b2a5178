"""specc.compiler.codegen: from a (verified) strategy to code and pictures.

The stage after `specc.synth` (it may import synth, compiler and lang).
"""
__all__ = []
