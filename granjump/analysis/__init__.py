"""granjump.analysis"""
