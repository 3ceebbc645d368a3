"""granjump.chute"""
