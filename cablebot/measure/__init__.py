"""Measurements: measured files, the camera-to-robot registration, and compare (the model
against a measurement).
"""
