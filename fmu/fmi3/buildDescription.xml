<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="ChaplyginSleigh" description="Compile with the FMI 3.0 headers on the include path; link with -lm">
    <SourceFileSet language="C99">
      <SourceFile name="sleigh_model.c"/>
      <SourceFile name="sleigh_math.c"/>
      <SourceFile name="dopri54.c"/>
      <SourceFile name="sleigh_instance.c"/>
      <SourceFile name="sleigh_host.c"/>
      <SourceFile name="sleigh_plant.c"/>
      <SourceFile name="fmi3_glue.c"/>
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
