"""granjump.dem"""
