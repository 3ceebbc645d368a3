"""granjump.theory"""
