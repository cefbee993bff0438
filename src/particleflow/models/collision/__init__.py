"""Collision models for particles that come too close."""
