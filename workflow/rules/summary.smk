# The design table, and every run's numbers gathered into one table.


rule design:
    output:
        "results/design.csv",
    params:
        runs=list(RUNS.values()),  # a change of the design rewrites the table
    run:
        from granjump.design import write_design_table

        write_design_table(params.runs, output[0])


rule summary:
    input:
        design="results/design.csv",
        jumps=expand("results/runs/{run}/jump.nc", run=RUNS),
    output:
        table=report("results/summary.csv", caption="../report/summary.rst", category="Summary"),
        points="results/summary_points.csv",
        netcdf="results/summary.nc",
    log:
        "logs/summary.log",
    shell:
        "{PYTHON:q} -m granjump summary --design {input.design:q} {input.jumps:q}"
        " -o {output.table:q} --points {output.points:q} --netcdf {output.netcdf:q} > {log:q} 2>&1"
