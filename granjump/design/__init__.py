"""granjump.design"""
