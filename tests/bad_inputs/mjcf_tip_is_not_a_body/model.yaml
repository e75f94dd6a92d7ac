name: two
mjcf: arm.xml
tip: lowr
