<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="SleighController" description="Compile with the FMI 3.0 headers on the include path; link with -lm">
    <SourceFileSet language="C99">
      <SourceFile name="controller_core.c"/>
      <SourceFile name="controller_instance.c"/>
      <SourceFile name="sleigh_host.c"/>
      <SourceFile name="controller_fmi3.c"/>
    </SourceFileSet>
  </BuildConfiguration>
</fmiBuildDescription>
