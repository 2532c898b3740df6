(* IEC 61131-3 standard function blocks, compiled with every project.
   Timers read the PLC clock of the instance through TIME() (milliseconds, the time of
   the current scan).  A TON whose IN rises in the scan at time t turns Q on in the
   first scan at a time >= t + PT. *)

FUNCTION_BLOCK TON
VAR_INPUT IN : BOOL; PT : TIME; END_VAR
VAR_OUTPUT Q : BOOL; ET : TIME; END_VAR
VAR running : BOOL; start : TIME; END_VAR
IF IN THEN
    IF NOT running THEN
        running := TRUE;
        start := TIME();
    END_IF;
    ET := TIME() - start;
    IF ET >= PT THEN
        ET := PT;
        Q := TRUE;
    ELSE
        Q := FALSE;
    END_IF;
ELSE
    running := FALSE;
    Q := FALSE;
    ET := T#0s;
END_IF;
END_FUNCTION_BLOCK

FUNCTION_BLOCK TOF
VAR_INPUT IN : BOOL; PT : TIME; END_VAR
VAR_OUTPUT Q : BOOL; ET : TIME; END_VAR
VAR running : BOOL; start : TIME; END_VAR
IF IN THEN
    running := FALSE;
    Q := TRUE;
    ET := T#0s;
ELSIF Q THEN
    IF NOT running THEN
        running := TRUE;
        start := TIME();
    END_IF;
    ET := TIME() - start;
    IF ET >= PT THEN
        ET := PT;
        Q := FALSE;
        running := FALSE;
    END_IF;
END_IF;
END_FUNCTION_BLOCK

FUNCTION_BLOCK TP
VAR_INPUT IN : BOOL; PT : TIME; END_VAR
VAR_OUTPUT Q : BOOL; ET : TIME; END_VAR
VAR previous : BOOL; start : TIME; END_VAR
IF IN AND NOT previous AND NOT Q THEN
    start := TIME();
    Q := TRUE;
END_IF;
IF Q THEN
    ET := TIME() - start;
    IF ET >= PT THEN
        ET := PT;
        Q := FALSE;
    END_IF;
ELSIF NOT IN THEN
    ET := T#0s;
END_IF;
previous := IN;
END_FUNCTION_BLOCK

FUNCTION_BLOCK R_TRIG
VAR_INPUT CLK : BOOL; END_VAR
VAR_OUTPUT Q : BOOL; END_VAR
VAR M : BOOL; END_VAR
Q := CLK AND NOT M;
M := CLK;
END_FUNCTION_BLOCK

FUNCTION_BLOCK F_TRIG
VAR_INPUT CLK : BOOL; END_VAR
VAR_OUTPUT Q : BOOL; END_VAR
VAR M : BOOL; END_VAR
Q := M AND NOT CLK;
M := CLK;
END_FUNCTION_BLOCK

FUNCTION_BLOCK CTU
VAR_INPUT CU : BOOL; R : BOOL; PV : INT; END_VAR
VAR_OUTPUT Q : BOOL; CV : INT; END_VAR
VAR M : BOOL; END_VAR
IF R THEN
    CV := 0;
ELSIF CU AND NOT M AND CV < 32767 THEN
    CV := CV + 1;
END_IF;
M := CU;
Q := CV >= PV;
END_FUNCTION_BLOCK

FUNCTION_BLOCK CTD
VAR_INPUT CD : BOOL; LD : BOOL; PV : INT; END_VAR
VAR_OUTPUT Q : BOOL; CV : INT; END_VAR
VAR M : BOOL; END_VAR
IF LD THEN
    CV := PV;
ELSIF CD AND NOT M AND CV > -32768 THEN
    CV := CV - 1;
END_IF;
M := CD;
Q := CV <= 0;
END_FUNCTION_BLOCK

FUNCTION_BLOCK RS
VAR_INPUT SET : BOOL; RESET1 : BOOL; END_VAR
VAR_OUTPUT Q1 : BOOL; END_VAR
Q1 := NOT RESET1 AND (SET OR Q1);
END_FUNCTION_BLOCK

FUNCTION_BLOCK SR
VAR_INPUT SET1 : BOOL; RESET : BOOL; END_VAR
VAR_OUTPUT Q1 : BOOL; END_VAR
Q1 := SET1 OR (NOT RESET AND Q1);
END_FUNCTION_BLOCK
