"""granjump.fields"""
