<?xml version="1.0" encoding="utf-8"?>
<project xmlns="http://www.plcopen.org/xml/tc6_0200">
  <fileHeader companyName="" productName="CODESYS" productVersion="CODESYS V3.5 SP16 Patch 3" creationDateTime="2026-11-02T14:07:31.5338475" />
  <contentHeader name="Demo.project" modificationDateTime="2026-11-02T14:05:12.0972113">
    <coordinateInfo>
      <fbd>
        <scaling x="1" y="1" />
      </fbd>
      <ld>
        <scaling x="1" y="1" />
      </ld>
      <sfc>
        <scaling x="1" y="1" />
      </sfc>
    </coordinateInfo>
    <addData>
      <data name="http://www.3s-software.com/plcopenxml/projectinformation" handleUnknown="implementation">
        <ProjectInformation />
      </data>
    </addData>
  </contentHeader>
  <types>
    <dataTypes>
      <dataType name="E_State">
        <baseType>
          <enum>
            <values>
              <value name="IDLE" value="0" />
              <value name="RUN" value="1" />
            </values>
            <baseType>
              <INT />
            </baseType>
          </enum>
        </baseType>
        <addData>
          <data name="http://www.3s-software.com/plcopenxml/attributes" handleUnknown="implementation">
            <Attributes>
              <Attribute Name="qualified_only" Value="" />
              <Attribute Name="strict" Value="" />
            </Attributes>
          </data>
          <data name="http://www.3s-software.com/plcopenxml/objectid" handleUnknown="discard">
            <ObjectId>2d1f5c8e-7a61-4c1b-9f0e-3c5b8a9d0e11</ObjectId>
          </data>
        </addData>
      </dataType>
      <dataType name="T_Vec">
        <baseType>
          <array>
            <dimension lower="1" upper="3" />
            <baseType>
              <REAL />
            </baseType>
          </array>
        </baseType>
        <addData>
          <data name="http://www.3s-software.com/plcopenxml/objectid" handleUnknown="discard">
            <ObjectId>5a0c2e47-1b9d-4f36-8e2a-7d4c6b1f9a02</ObjectId>
          </data>
        </addData>
      </dataType>
    </dataTypes>
    <pous>
      <pou name="FC_Scale" pouType="function">
        <interface>
          <returnType>
            <REAL />
          </returnType>
          <inputVars>
            <variable name="rX">
              <type>
                <REAL />
              </type>
            </variable>
            <variable name="rK">
              <type>
                <REAL />
              </type>
              <documentation>
                <xhtml xmlns="http://www.w3.org/1999/xhtml">gain</xhtml>
              </documentation>
            </variable>
          </inputVars>
        </interface>
        <body>
          <ST>
            <xhtml xmlns="http://www.w3.org/1999/xhtml">FC_Scale := rX * rK;</xhtml>
          </ST>
        </body>
        <addData>
          <data name="http://www.3s-software.com/plcopenxml/objectid" handleUnknown="discard">
            <ObjectId>8b6e1d20-4c3a-47f5-a1d9-0e2f7c5b3a44</ObjectId>
          </data>
        </addData>
      </pou>
      <pou name="FB_Ramp" pouType="functionBlock">
        <interface>
          <inputVars>
            <variable name="rTarget">
              <type>
                <REAL />
              </type>
            </variable>
            <variable name="rStep">
              <type>
                <REAL />
              </type>
              <initialValue>
                <simpleValue value="REAL#1.0" />
              </initialValue>
              <documentation>
                <xhtml xmlns="http://www.w3.org/1999/xhtml">largest change per call</xhtml>
              </documentation>
            </variable>
          </inputVars>
          <outputVars>
            <variable name="rOut">
              <type>
                <REAL />
              </type>
            </variable>
            <variable name="eState">
              <type>
                <derived name="E_State" />
              </type>
            </variable>
          </outputVars>
          <localVars>
            <variable name="diCalls">
              <type>
                <DINT />
              </type>
            </variable>
          </localVars>
          <tempVars>
            <variable name="rGap">
              <type>
                <REAL />
              </type>
            </variable>
          </tempVars>
        </interface>
        <body>
          <ST>
            <xhtml xmlns="http://www.w3.org/1999/xhtml">// move rOut towards rTarget by at most rStep
diCalls := diCalls + 1;
rGap := rTarget - rOut;
IF ABS(rGap) &lt;= rStep THEN
	rOut := rTarget;
	eState := E_State.IDLE;
ELSE
	rOut := rOut + SEL(rGap &gt; REAL#0.0, -rStep, rStep);
	eState := E_State.RUN;
END_IF</xhtml>
          </ST>
        </body>
        <addData>
          <data name="http://www.3s-software.com/plcopenxml/objectid" handleUnknown="discard">
            <ObjectId>c3a9f4d1-6e2b-4b80-9d57-1a8e0f6c2b55</ObjectId>
          </data>
        </addData>
      </pou>
      <pou name="PLC_PRG" pouType="program">
        <interface>
          <localVars>
            <variable name="fbRamp">
              <type>
                <derived name="FB_Ramp" />
              </type>
            </variable>
            <variable name="arV">
              <type>
                <derived name="T_Vec" />
              </type>
            </variable>
            <variable name="arHist">
              <type>
                <array>
                  <dimension lower="0" upper="1" />
                  <baseType>
                    <INT />
                  </baseType>
                </array>
              </type>
              <initialValue>
                <arrayValue>
                  <value repetitionValue="2">
                    <simpleValue value="-1" />
                  </value>
                </arrayValue>
              </initialValue>
            </variable>
            <variable name="rY">
              <type>
                <REAL />
              </type>
              <documentation>
                <xhtml xmlns="http://www.w3.org/1999/xhtml">the scaled ramp</xhtml>
              </documentation>
            </variable>
          </localVars>
          <localVars constant="true">
            <variable name="TARGET">
              <type>
                <REAL />
              </type>
              <initialValue>
                <simpleValue value="REAL#10.0" />
              </initialValue>
            </variable>
          </localVars>
        </interface>
        <body>
          <ST>
            <xhtml xmlns="http://www.w3.org/1999/xhtml">GVL_Demo.iCount := GVL_Demo.iCount + 1;
(* the ramp, in steps of 4 *)
fbRamp(rTarget := TARGET, rStep := REAL#4.0);
rY := FC_Scale(fbRamp.rOut, GVL_Demo.rGain);
arV[GVL_Demo.iCount MOD 3 + 1] := rY;
arHist[GVL_Demo.iCount MOD 2] := GVL_Demo.iCount;</xhtml>
          </ST>
        </body>
        <addData>
          <data name="http://www.3s-software.com/plcopenxml/objectid" handleUnknown="discard">
            <ObjectId>f0e1d2c3-b4a5-4968-8776-5a4b3c2d1e66</ObjectId>
          </data>
        </addData>
        <documentation>
          <xhtml xmlns="http://www.w3.org/1999/xhtml">The demo program: a ramp, scaled by the GVL's gain.</xhtml>
        </documentation>
      </pou>
    </pous>
  </types>
  <instances>
    <configurations />
  </instances>
  <addData>
    <data name="http://www.3s-software.com/plcopenxml/globalvars" handleUnknown="implementation">
      <globalVars name="GVL_Demo">
        <variable name="rGain">
          <type>
            <REAL />
          </type>
          <initialValue>
            <simpleValue value="2.5" />
          </initialValue>
        </variable>
        <variable name="iCount">
          <type>
            <INT />
          </type>
        </variable>
        <addData>
          <data name="http://www.3s-software.com/plcopenxml/attributes" handleUnknown="implementation">
            <Attributes>
              <Attribute Name="qualified_only" Value="" />
            </Attributes>
          </data>
        </addData>
      </globalVars>
    </data>
    <data name="http://www.3s-software.com/plcopenxml/projectstructure" handleUnknown="discard">
      <ProjectStructure>
        <Object Name="E_State" ObjectId="2d1f5c8e-7a61-4c1b-9f0e-3c5b8a9d0e11" />
        <Object Name="T_Vec" ObjectId="5a0c2e47-1b9d-4f36-8e2a-7d4c6b1f9a02" />
        <Object Name="FC_Scale" ObjectId="8b6e1d20-4c3a-47f5-a1d9-0e2f7c5b3a44" />
        <Object Name="FB_Ramp" ObjectId="c3a9f4d1-6e2b-4b80-9d57-1a8e0f6c2b55" />
        <Object Name="PLC_PRG" ObjectId="f0e1d2c3-b4a5-4968-8776-5a4b3c2d1e66" />
        <Object Name="GVL_Demo" />
      </ProjectStructure>
    </data>
  </addData>
</project>
