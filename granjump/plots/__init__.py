"""granjump.plots"""
