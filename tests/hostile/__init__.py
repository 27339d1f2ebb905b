"""Hostile input, races and resource abuse (issue 20): each test names the defect it closes."""
