"""Utilities shared by every room: YAML and parameter files with line-numbered errors,
certificates, the deadline pacer and the OPC UA value codec.

A leaf: it imports none of ``vessel_model``, ``plc`` or ``hil_bench``.
"""
