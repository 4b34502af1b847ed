<?xml version="1.0" encoding="utf-8"?>
<Configuration>
  <Powerflow>
    <networkConfiguration_v33>case.raw</networkConfiguration_v33>
    <maxIteration>50</maxIteration>
    <tolerance>1.0e-10</tolerance>
    <qLimit>false</qLimit>
    <UseNonLinear>false</UseNonLinear>
    <LinearSolver>
      <PETScOptions>
        -ksp_type preonly
        -pc_type lu
        -pc_factor_mat_ordering_type amd
        -pc_factor_shift_type NONZERO
      </PETScOptions>
    </LinearSolver>
  </Powerflow>
  <Dynamic_simulation>
    <generatorParameters>case.dyr</generatorParameters>
    <simulationTime>5.000015</simulationTime>
    <timeStep>0.005</timeStep>
    <voltageFile>voltages.csv</voltageFile>
    <Events>
      <faultEvent>
        <beginFault>1.000005</beginFault>
        <endFault>1.1000100000000002</endFault>
        <faultBranch>16 17</faultBranch>
        <timeStep>0.005</timeStep>
      </faultEvent>
    </Events>
    <observations>
      <observation><type>bus</type><busID>1</busID></observation>
      <observation><type>bus</type><busID>2</busID></observation>
      <observation><type>bus</type><busID>3</busID></observation>
      <observation><type>bus</type><busID>4</busID></observation>
      <observation><type>bus</type><busID>5</busID></observation>
      <observation><type>bus</type><busID>6</busID></observation>
      <observation><type>bus</type><busID>7</busID></observation>
      <observation><type>bus</type><busID>8</busID></observation>
      <observation><type>bus</type><busID>9</busID></observation>
      <observation><type>bus</type><busID>10</busID></observation>
      <observation><type>bus</type><busID>11</busID></observation>
      <observation><type>bus</type><busID>12</busID></observation>
      <observation><type>bus</type><busID>13</busID></observation>
      <observation><type>bus</type><busID>14</busID></observation>
      <observation><type>bus</type><busID>15</busID></observation>
      <observation><type>bus</type><busID>16</busID></observation>
      <observation><type>bus</type><busID>17</busID></observation>
      <observation><type>bus</type><busID>18</busID></observation>
      <observation><type>bus</type><busID>19</busID></observation>
      <observation><type>bus</type><busID>20</busID></observation>
      <observation><type>bus</type><busID>21</busID></observation>
      <observation><type>bus</type><busID>22</busID></observation>
      <observation><type>bus</type><busID>23</busID></observation>
      <observation><type>bus</type><busID>24</busID></observation>
      <observation><type>bus</type><busID>25</busID></observation>
      <observation><type>bus</type><busID>26</busID></observation>
      <observation><type>bus</type><busID>27</busID></observation>
      <observation><type>bus</type><busID>28</busID></observation>
      <observation><type>bus</type><busID>29</busID></observation>
      <observation><type>bus</type><busID>30</busID></observation>
      <observation><type>bus</type><busID>31</busID></observation>
      <observation><type>bus</type><busID>32</busID></observation>
      <observation><type>bus</type><busID>33</busID></observation>
      <observation><type>bus</type><busID>34</busID></observation>
      <observation><type>bus</type><busID>35</busID></observation>
      <observation><type>bus</type><busID>36</busID></observation>
      <observation><type>bus</type><busID>37</busID></observation>
      <observation><type>bus</type><busID>38</busID></observation>
      <observation><type>bus</type><busID>39</busID></observation>
      <observation><type>bus</type><busID>504</busID></observation>
      <observation><type>bus</type><busID>507</busID></observation>
      <observation><type>bus</type><busID>508</busID></observation>
      <observation><type>bus</type><busID>518</busID></observation>
      <observation><type>generator</type><busID>30</busID><generatorID>1</generatorID></observation>
      <observation><type>generator</type><busID>31</busID><generatorID>1</generatorID></observation>
      <observation><type>generator</type><busID>32</busID><generatorID>1</generatorID></observation>
      <observation><type>generator</type><busID>33</busID><generatorID>1</generatorID></observation>
      <observation><type>generator</type><busID>34</busID><generatorID>1</generatorID></observation>
      <observation><type>generator</type><busID>35</busID><generatorID>1</generatorID></observation>
      <observation><type>generator</type><busID>36</busID><generatorID>1</generatorID></observation>
      <observation><type>generator</type><busID>37</busID><generatorID>1</generatorID></observation>
      <observation><type>generator</type><busID>38</busID><generatorID>1</generatorID></observation>
      <observation><type>generator</type><busID>39</busID><generatorID>1</generatorID></observation>
    </observations>
    <suppressWatchFiles>true</suppressWatchFiles>
    <LinearSolver>
      <SolutionTolerance>1.0E-12</SolutionTolerance>
      <ForceSerial>true</ForceSerial>
      <InitialGuessZero>true</InitialGuessZero>
      <SerialMatrixConstant>true</SerialMatrixConstant>
      <PETScOptions>
        -ksp_type preonly
        -pc_type lu
        -pc_factor_mat_ordering_type amd
        -pc_factor_shift_type NONZERO
      </PETScOptions>
    </LinearSolver>
  </Dynamic_simulation>
</Configuration>
