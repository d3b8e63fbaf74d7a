"""Routing files: the YAML reader with line numbers (yaml_nodes) and the routing file itself
(routing_file).
"""
